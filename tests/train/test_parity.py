"""Train/serve parity: a training sample renders to the very text the served template renders for it.

Three renderings of each exported example are compared, per model family (tiny Qwen2.5-VL, Qwen3-VL, Qwen3.5):

* the ShareGPT example as LLaMA-Factory's Qwen templates render it: the system slot holds the exported system
  text (which carries the tools block), the user slot the user text with each ``<image>`` as a vision block,
  then the answer; the Reasoning templates (``qwen3_5`` with ``enable_thinking: false``) put an empty think
  block before it. With ``WAA_LLAMAFACTORY_PYTHON`` naming a Python that has LLaMA-Factory 0.9.5, its own
  data pipeline renders them (tokenised, image tokens expanded) and is compared too;
* what ``waa train`` encodes (:func:`waa.train.encode.prompt_text` + target);
* what a server renders for the request a pilot sends: the chat template applied to the messages with
  ``image_url`` parts and the tools, with the generation prompt.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

from tests.train.served import served_messages
from waa.train.chat_template import LLAMAFACTORY_SETTINGS, chat_template, variant_for
from waa.train.export import ExportConfig, export
from waa.train.tiny import FAMILIES, TinyModelConfig, build_tiny_model

VISION = "<|vision_start|><|image_pad|><|vision_end|>"


@pytest.fixture(scope="module", params=FAMILIES)
def family(request, lift_run, teacher_run, tmp_path_factory):
    """A tiny model of the family and the export of both lift episodes, token-counted with its processor."""
    root = tmp_path_factory.mktemp(f"parity_{request.param}")
    model = build_tiny_model(root / "model", TinyModelConfig(family=request.param))
    runs = [str(lift_run), str(teacher_run)]
    export(ExportConfig(runs=runs, out=str(root / "ds"), in_domain="0-49", processor=str(model)))
    return request.param, model, root / "ds"


def sharegpt(ds: Path) -> list[dict]:
    return json.loads((ds / "waa_pilot_train.json").read_text())


def hf_rows(ds: Path):
    from waa.train.dataset import load_split

    return load_split(str(ds), "train")


def llamafactory_text(example: dict, family: str) -> tuple[str, str]:
    """``(prompt, response)`` of a ShareGPT example in the slot format of LLaMA-Factory's Qwen templates."""
    (user, answer) = example["messages"]
    think = "<think>\n\n</think>\n\n" if LLAMAFACTORY_SETTINGS[family].get("enable_thinking") is False else ""
    prompt = (
        f"<|im_start|>system\n{example['system']}<|im_end|>\n"
        f"<|im_start|>user\n{user['content'].replace('<image>', VISION)}<|im_end|>\n<|im_start|>assistant\n{think}"
    )
    return prompt, answer["content"] + "<|im_end|>\n"


def test_training_text_is_the_served_text(family):
    """LLaMA-Factory's rendering of each ShareGPT example = what waa train encodes = what the server renders."""
    from transformers import AutoProcessor

    from waa.train.encode import prompt_text

    name, model, ds = family
    processor = AutoProcessor.from_pretrained(model)
    assert processor.chat_template == chat_template(variant_for(name))
    examples, rows = sharegpt(ds), hf_rows(ds)
    assert len(examples) == len(rows) > 10
    for example, row in zip(examples, rows, strict=True):
        lf_prompt, lf_response = llamafactory_text(example, name)
        trained = prompt_text(processor, row)
        tools = json.loads(row["tools"])
        served = processor.apply_chat_template(
            served_messages(row), tools=tools, add_generation_prompt=True, tokenize=False
        )
        assert lf_prompt == trained == served
        assert lf_response == row["target"] + "<|im_end|>\n"


LF_SCRIPT = r"""
import json, sys
from llamafactory.data import get_dataset, get_template_and_fix_tokenizer
from llamafactory.hparams import get_train_args
from llamafactory.model import load_tokenizer

model, ds, out, dest, settings = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], json.loads(sys.argv[5])
args = dict(model_name_or_path=model, dataset="waa_pilot_train", dataset_dir=ds, media_dir=ds, stage="sft",
            do_train=True, finetuning_type="lora", lora_target="all", output_dir=out, cutoff_len=65536,
            overwrite_cache=True, report_to="none", **settings)
model_args, data_args, training_args, _, _ = get_train_args(args)
tm = load_tokenizer(model_args)
template = get_template_and_fix_tokenizer(tm["tokenizer"], data_args)
rows = get_dataset(template, model_args, data_args, training_args, stage="sft", **tm)["train_dataset"]
tok = tm["tokenizer"]
found = []
for r in rows:
    start = next(i for i, label in enumerate(r["labels"]) if label != -100)
    found.append({"prompt": tok.decode(r["input_ids"][:start]), "response": tok.decode(r["input_ids"][start:])})
open(dest, "w").write(json.dumps(found))
"""


@pytest.mark.skipif(
    not os.environ.get("WAA_LLAMAFACTORY_PYTHON"),
    reason="set WAA_LLAMAFACTORY_PYTHON to a Python with LLaMA-Factory 0.9.5 (its own venv) to render with it",
)
def test_llamafactory_renders_the_served_text(family, tmp_path):
    """LLaMA-Factory 0.9.5's own pipeline (dataset_info.json, ShareGPT converter, template, image plugin) tokenises
    each example to the served prompt with its image tokens expanded, and labels exactly the target."""
    from transformers import AutoProcessor

    from waa.train.encode import _rgb, prompt_text

    name, model, ds = family
    script, dest = tmp_path / "render.py", tmp_path / "rendered.json"
    script.write_text(LF_SCRIPT)
    env = dict(os.environ, HF_HUB_OFFLINE="1", OMP_NUM_THREADS="1")
    settings = json.dumps(LLAMAFACTORY_SETTINGS[name])
    argv = [
        os.environ["WAA_LLAMAFACTORY_PYTHON"],
        str(script),
        str(model),
        str(ds),
        str(tmp_path / "o"),
        str(dest),
        settings,
    ]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=900, env=env, check=False)
    assert r.returncode == 0, r.stderr[-3000:]
    rendered = json.loads(dest.read_text())
    processor = AutoProcessor.from_pretrained(model)
    rows = hf_rows(ds)
    assert len(rendered) == len(rows)
    for lf, row in zip(rendered, rows, strict=True):
        ids = processor(text=[prompt_text(processor, row)], images=_rgb(row["images"]), return_tensors="pt")[
            "input_ids"
        ]
        assert lf["prompt"] == processor.tokenizer.decode(ids[0])
        assert lf["response"] == row["target"] + "<|im_end|>\n"
