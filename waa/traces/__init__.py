"""Episode traces: an append-only record of what the pilot saw and did, turn by turn.

Writing::

    w = EpisodeWriter(folder, EpisodeInfo(task, init_index, instruction, pilot={"name": "scripted"}))
    w.note_backend("grounding", "sim", privileged=True)
    w.record_turn(prompt=text, call=call, feedback=fb, canvas=canvas_rgb, state=world.get_state(),
                  context=control.snapshot(), timing={"observe_s": ..., "tool_s": ...})
    w.finish(success=world.success(), terminated_by="finish_task")
    write_report(folder)

Reading: ``EpisodeTrace.open(folder)``.
"""

from waa.traces.errors import TraceError, TraceFormatError, TraceWriteError
from waa.traces.jsonable import to_jsonable
from waa.traces.reader import EpisodeTrace, TraceWarning
from waa.traces.records import TRACE_FORMAT, BackendUse, EpisodeInfo, TurnRecord
from waa.traces.report import render_report, write_report
from waa.traces.sft import sft_sample, sft_samples
from waa.traces.states import load_state, save_state
from waa.traces.writer import EpisodeWriter

__all__ = [
    "TRACE_FORMAT",
    "BackendUse",
    "EpisodeInfo",
    "EpisodeTrace",
    "EpisodeWriter",
    "TraceError",
    "TraceFormatError",
    "TraceWarning",
    "TraceWriteError",
    "TurnRecord",
    "load_state",
    "render_report",
    "save_state",
    "sft_sample",
    "sft_samples",
    "to_jsonable",
    "write_report",
]
