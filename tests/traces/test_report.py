"""The HTML episode report: parses, shows every turn and the header, survives copying the folder."""

import shutil
from html.parser import HTMLParser

from tests.traces.fakes import turn_kwargs
from waa.tools import ToolCall
from waa.traces import EpisodeTrace, EpisodeWriter, render_report, write_report


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sections, self.images, self.text = [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.sections.append(a.get("id"))
        if tag == "img":
            self.images.append(a["src"])

    def handle_data(self, data):
        self.text.append(data)


def _episode(folder, info):
    w = EpisodeWriter(folder, info)
    w.note_backend("grounding", "sim", privileged=True)
    for i in (1, 2):
        w.record_turn(**turn_kwargs(i))
    bad = ToolCall("execute_action", '{"action_id": "<script>"}', tool_class="execution", error="refused")
    kw = turn_kwargs(3) | {
        "call": bad,
        "feedback": {"ok": False, "message": "<b>no</b>", "moved_robot": False},
    }
    w.record_turn(**kw)
    w.finish(success=False, failure_reason="cube not lifted", terminated_by="budget")


def _parse(text):
    p = _Collect()
    p.feed(text)
    return p


def test_report_has_header_and_every_turn(tmp_path, info):
    """Each turn shows its image, call and feedback; the header shows outcome and privileged backends."""
    _episode(tmp_path / "ep", info)
    path = write_report(tmp_path / "ep")
    html = path.read_text()
    p = _parse(html)
    assert p.sections == ["turn-1", "turn-2", "turn-3"]
    assert p.images == ["canvas/turn_0001.png", "canvas/turn_0002.png", "canvas/turn_0003.png"]
    text = " ".join(p.text)
    for needle in (
        "lift the red cube",
        "failure",
        "cube not lifted",
        "privileged",
        "rotate_tcp_delta(angle_deg=5.0)",
    ):
        assert needle in text
    assert "<script>" not in html and "<b>no</b>" not in html  # model text is escaped
    assert 'execute_action({"action_id": "<script>"})' in text


def test_report_works_after_copying_folder(tmp_path, info):
    """Relative image paths resolve inside a copied folder; a report written elsewhere embeds its images."""
    _episode(tmp_path / "ep", info)
    write_report(tmp_path / "ep")
    shutil.copytree(tmp_path / "ep", tmp_path / "copy")
    p = _parse((tmp_path / "copy" / "report.html").read_text())
    assert all((tmp_path / "copy" / src).is_file() for src in p.images)
    out = write_report(tmp_path / "copy", out=tmp_path / "alone.html")
    assert all(src.startswith("data:image/png;base64,") for src in _parse(out.read_text()).images)


def test_render_report_without_turns(tmp_path, info):
    """An episode killed before its first turn still renders a header."""
    EpisodeWriter(tmp_path, info).close()
    html = render_report(EpisodeTrace.open(tmp_path))
    assert "<section" not in html and "robosuite/lift" in html


def test_a_canvas_path_out_of_the_folder_is_not_shown_and_the_rest_renders(tmp_path, info):
    """A turn whose Canvas path leaves the folder is reported as refused; nothing outside is embedded."""
    import json

    (tmp_path / "secret.png").write_bytes(b"not for the report")
    folder = tmp_path / "ep"
    _episode(folder, info)
    lines = (folder / "turns.jsonl").read_text().splitlines()
    first = json.loads(lines[0])
    first["canvas"] = "../secret.png"
    (folder / "turns.jsonl").write_text("\n".join([json.dumps(first), *lines[1:]]) + "\n")
    page = render_report(EpisodeTrace.open(folder), embed_images=True)
    assert "Canvas not shown" in page and "is refused" in page and page.count("data:image/png;base64,") == 2
