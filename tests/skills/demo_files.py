"""A small LIBERO-layout HDF5 demonstration file, written by tests."""

import json

import h5py
import numpy as np

T = 40
CLOSE_AT, OPEN_AT = 12, 30  # first timestep with the gripper commanded closed / open again


def libero_file(path, n_demos=2):
    rng = np.random.default_rng(0)
    with h5py.File(path, "w") as h:
        data = h.create_group("data")
        data.attrs["problem_info"] = json.dumps({"language_instruction": "turn on the stove"})
        for d in range(n_demos):
            g = data.create_group(f"demo_{d}")
            act = np.zeros((T, 7))
            act[:, -1] = -1.0
            act[CLOSE_AT:OPEN_AT, -1] = 1.0
            g["actions"] = act
            obs = g.create_group("obs")
            pos = np.zeros((T, 3)) + [0.4, 0.0, 0.2]
            pos[OPEN_AT - 10 : OPEN_AT, 2] += np.linspace(0.0, 0.1, 10)  # a lift while closed
            obs["ee_pos"] = pos
            obs["ee_ori"] = rng.normal(size=(T, 3)) * 0.5
            fingers = np.where(act[:, -1:] > 0, 0.01, 0.04)
            obs["gripper_states"] = np.concatenate([fingers, -fingers], axis=1)
            img = np.zeros((T, 8, 8, 3), np.uint8)
            img[:, 0, :, 0] = 255  # top row red as stored
            obs["agentview_rgb"] = img
            obs["eye_in_hand_rgb"] = img
    return path
