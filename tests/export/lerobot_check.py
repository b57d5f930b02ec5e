"""Run inside a venv that has lerobot (not waa): load a dataset with LeRobotDataset and iterate every frame.

Usage: python lerobot_check.py DATASET EXPECTED.npz BACKEND — prints one JSON line with what it found.
EXPECTED.npz holds, per video key, the recorded frames (N, H, W, 3) the decoded ones are compared with.
"""

import json
import sys

import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset


def main() -> None:
    root, expected_path, backend = sys.argv[1], sys.argv[2], sys.argv[3]
    import lerobot

    ds = LeRobotDataset("waa/export-check", root=root, video_backend=backend)
    with np.load(expected_path, allow_pickle=False) as z:
        expected = {k: z[k] for k in z.files}
    worst, tasks, done, per_episode = 0.0, set(), 0, {}
    for i in range(len(ds)):
        item = ds[i]
        ep = int(item["episode_index"])
        per_episode[ep] = per_episode.get(ep, 0) + 1
        tasks.add(item["task"])
        done += bool(item["next.done"])
        frame = int(item["frame_index"])
        for key in ds.meta.video_keys:
            got = (item[key].numpy().transpose(1, 2, 0) * 255.0).round()
            worst = max(worst, float(np.abs(got - expected[key][frame]).mean()))
        assert abs(float(item["timestamp"]) - frame / ds.fps) < 1e-4
        assert tuple(item["action"].shape) == (8,) and tuple(item["observation.state"].shape) == (8,)
    print(
        json.dumps(
            {
                "lerobot": lerobot.__version__,
                "frames": len(ds),
                "episodes": ds.num_episodes,
                "per_episode": per_episode,
                "tasks": sorted(tasks),
                "done": done,
                "worst_mean_abs_diff": worst,
                "video_keys": ds.meta.video_keys,
                "fps": ds.fps,
            }
        )
    )


if __name__ == "__main__":
    main()
