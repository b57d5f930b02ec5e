"""``waa sft export``, ``waa sft review``, ``waa sft tiny-model`` and ``waa train`` (registered into :mod:`waa.cli`)."""

from __future__ import annotations

import argparse
import sys

from waa.commands import command
from waa.config_flags import FloatArg, IntArg, LookupArg, PathArg, name_arg
from waa.traces.errors import TraceFormatError
from waa.train.errors import TrainError

_EXTRA = "the training stack is an optional extra: .venv/bin/pip install -c requirements.lock -e '.[train]'"


def _fail(name: str, exc: Exception) -> int:
    print(f"waa {name}: error: {exc}", file=sys.stderr)
    return 2


def _init_ranges(text: str) -> str:
    """``text`` when it reads as init ranges (``0-24`` or ``0-24,40-44``)."""
    from waa.train.export import parse_ranges

    try:
        parse_ranges(text)
    except TrainError as e:
        raise ValueError(str(e)) from None
    return text


def _family(text: str) -> str:
    """``text`` when it names a model family ``waa sft tiny-model`` builds."""
    from waa.train.tiny import FAMILIES

    if text not in FAMILIES:
        raise ValueError(f"unknown family {text!r}; choose one of {', '.join(FAMILIES)}")
    return text


def _sft_args(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="sft_command", required=True)
    e = sub.add_parser("export", help="successful episodes -> LLaMA-Factory ShareGPT + datasets copy + card")
    e.add_argument(
        "runs",
        nargs="+",
        type=PathArg("dir"),
        help="episode folders, or folders holding them (e.g. a `waa eval` output)",
    )
    e.add_argument("--out", required=True, type=PathArg("dir", output=True), help="dataset folder")
    e.add_argument(
        "--in-domain",
        default="0-24",
        type=LookupArg(_init_ranges, "init ranges, e.g. 0-24"),
        help="init ranges of the train split (default 0-24); others: ood",
    )
    e.add_argument(
        "--review",
        type=PathArg("file", suffixes=(".json",), specials=("none",)),
        help="review decisions (a dataset's review.json, or the review page's decisions.json): the recovery "
        "segments accepted there enter; without it none do (all are listed for review); `none` also discards "
        "the decisions of an --out dataset being replaced",
    )
    e.add_argument(
        "--keep-reasoning",
        action="store_true",
        help="keep the teacher's OBSERVED / INTENT text in the targets (the prompt then keeps asking for it)",
    )
    e.add_argument(
        "--processor", type=PathArg("dir"), help="model folder whose processor counts tokens per example for the card"
    )
    e.add_argument(
        "--name", default="waa_pilot", type=name_arg(), help="dataset name (file prefix, dataset_info.json key)"
    )
    e.add_argument("--overwrite", action="store_true", help="replace a non-empty --out folder")
    r = sub.add_parser("review", help="list a dataset's recovery segments (text + review/index.html) and decide them")
    r.add_argument("dataset", type=PathArg("dir", what="a `waa sft export` dataset folder"), help="dataset folder")
    r.add_argument(
        "--accept", action="append", type=name_arg(), default=[], metavar="ID", help="accept a segment (repeatable)"
    )
    r.add_argument(
        "--reject", action="append", type=name_arg(), default=[], metavar="ID", help="reject a segment (repeatable)"
    )
    r.add_argument("--accept-defaults", action="store_true", help="every pending segment takes its rule default")
    r.add_argument(
        "--decisions",
        type=PathArg("file", suffixes=(".json",)),
        help="decisions saved from the review page (or another review.json) to merge",
    )
    t = sub.add_parser(
        "tiny-model", help="a tiny random-weight Qwen-VL / Qwen3.5 with an offline tokenizer (tests, CI)"
    )
    t.add_argument(
        "--family",
        default="qwen2_5_vl",
        type=LookupArg(_family, "qwen2_5_vl | qwen3_vl | qwen3_5"),
        help="qwen2_5_vl (default) | qwen3_vl | qwen3_5",
    )
    t.add_argument("--out", required=True, type=PathArg("dir", output=True), help="model folder")
    t.add_argument("--seed", type=IntArg(0), default=0, help="weight seed")


def _review(args: argparse.Namespace) -> int:
    from waa.train.review import listing, review_dataset

    try:
        s = review_dataset(args.dataset, args.accept, args.reject, args.accept_defaults, args.decisions)
    except (TrainError, TraceFormatError) as exc:  # a refused review file reads 'FILE: reason'
        return _fail("sft review", exc)
    print(listing(s.segments, s.applied))
    print(f"page with the Canvases: {args.dataset}/review/index.html")
    if s.changed:
        print(f"{len(s.changed)} decision(s) written to {args.dataset}/review.json")
    stale = s.stale()
    if stale:
        runs = " ".join(s.runs) or "RUNS..."
        print(
            f"{len(stale)} decision(s) differ from what the dataset holds; apply them: waa sft export {runs} "
            f"--out {args.dataset} --overwrite --review {args.dataset}/review.json"
        )
    return 0


@command("sft", _sft_args)
def _sft(args: argparse.Namespace) -> int:
    """Supervised fine-tuning data: `waa sft export` (traces -> dataset), `waa sft review` (recovery segments),
    `waa sft tiny-model` (test model)."""
    if args.sft_command == "review":
        return _review(args)
    if args.sft_command == "export":
        from waa.train.export import ExportConfig, export

        try:
            s = export(
                ExportConfig(
                    runs=args.runs,
                    out=args.out,
                    in_domain=args.in_domain,
                    review=args.review,
                    keep_reasoning=args.keep_reasoning,
                    processor=args.processor,
                    overwrite=args.overwrite,
                    name=args.name,
                )
            )
        except (TrainError, TraceFormatError) as exc:  # a refused trace file reads 'FILE: reason'
            return _fail("sft export", exc)
        except ImportError as exc:
            return _fail("sft export", f"{exc}; {_EXTRA}")
        print(
            f"{s.out}: train {s.examples['train']} / ood {s.examples['ood']} examples from {s.episodes_used} episodes "
            f"({s.episodes_skipped} skipped, {s.recovery_examples} recovery examples); card: {s.out}/README.md"
        )
        if s.segments:
            print(
                f"recovery segments: {s.segments} found, {s.segments_accepted} accepted, {s.segments_pending} pending "
                f"review: waa sft review {s.out}"
            )
        return 0
    from waa.train.tiny import TinyModelConfig, build_tiny_model

    try:
        out = build_tiny_model(args.out, TinyModelConfig(family=args.family, seed=args.seed))
    except TrainError as exc:
        return _fail("sft tiny-model", exc)
    except ImportError as exc:
        return _fail("sft tiny-model", f"{exc}; {_EXTRA}")
    print(out)
    return 0


def _train_args(p: argparse.ArgumentParser) -> None:
    from waa.train.config import TrainConfig

    d = TrainConfig(dataset="", base_model="", out="")
    p.add_argument("--dataset", required=True, type=PathArg("dir"), help="a `waa sft export` folder")
    p.add_argument(
        "--base-model",
        required=True,
        type=PathArg("dir"),
        help="local model folder (checkpoint or `waa sft tiny-model`)",
    )
    p.add_argument(
        "--out", required=True, type=PathArg("dir", output=True), help="adapter folder (plus log, loss plot, summary)"
    )
    p.add_argument("--split", default=d.split, choices=("train", "ood"), help=f"split to train on (default {d.split})")
    p.add_argument("--epochs", type=FloatArg(0), default=d.epochs, help=f"default {d.epochs:g} (paper table 5)")
    p.add_argument(
        "--max-steps", type=IntArg(1, also=(-1,)), default=d.max_steps, help="stop after N optimizer steps (smoke runs)"
    )
    p.add_argument(
        "--lr",
        type=FloatArg(0, 1, lo_open=True, hi_open=True),
        default=d.learning_rate,
        help=f"peak learning rate (default {d.learning_rate})",
    )
    p.add_argument("--batch-size", type=IntArg(1), default=d.batch_size, help=f"per device (default {d.batch_size})")
    p.add_argument(
        "--global-batch",
        type=IntArg(1),
        default=d.global_batch,
        help=f"examples per optimizer step over all devices (default {d.global_batch}, paper table 5); "
        "the gradient accumulation is global-batch / (batch-size x world size)",
    )
    p.add_argument(
        "--world-size",
        type=IntArg(1),
        help="devices the run spans (default: WORLD_SIZE from torchrun / accelerate, else 1); checked against "
        "the global batch before anything loads",
    )
    p.add_argument("--max-length", type=IntArg(1), default=d.max_length, help=f"tokens (default {d.max_length})")
    p.add_argument("--lora-r", type=IntArg(1), default=d.lora_r, help=f"default {d.lora_r}")
    p.add_argument("--lora-alpha", type=IntArg(1), default=d.lora_alpha, help=f"default {d.lora_alpha}")
    p.add_argument("--merge", action="store_true", help="also write OUT/merged (base + adapter, a servable folder)")
    p.add_argument("--seed", type=IntArg(0), default=d.seed, help="LoRA init and data order seed")


@command("train", _train_args)
def _train(args: argparse.Namespace) -> int:
    """LoRA SFT of a pilot on an exported dataset (paper table 5 defaults; loss on the target call only)."""
    from waa.train.config import TrainConfig

    try:
        config = TrainConfig(
            dataset=args.dataset,
            base_model=args.base_model,
            out=args.out,
            split=args.split,
            epochs=args.epochs,
            max_steps=args.max_steps,
            learning_rate=args.lr,
            batch_size=args.batch_size,
            global_batch=args.global_batch,
            world_size=args.world_size,
            max_length=args.max_length,
            lora_r=args.lora_r,
            lora_alpha=args.lora_alpha,
            merge=args.merge,
            seed=args.seed,
        )
        config.check_paths()
        from waa.train.trainer import train

        s = train(config)
    except (TrainError, TraceFormatError) as exc:  # a refused dataset file reads 'FILE: reason'
        return _fail("train", exc)
    except ImportError as exc:
        return _fail("train", f"{exc}; {_EXTRA}")
    print(
        f"{s.out}: {s.steps} steps on {s.examples} examples ({s.skipped_too_long} too long; global batch "
        f"{s.global_batch} = {config.batch_size} x {s.world_size} device(s) x {s.grad_accumulation} accumulated), loss "
        f"{s.first_loss:.4f} -> {s.last_loss:.4f}; {s.examples_per_s} examples/s, {s.tokens_per_s} tokens/s on "
        f"{s.device}; loss plot {s.out}/loss.png"
    )
    return 0
