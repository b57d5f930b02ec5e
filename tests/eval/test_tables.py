"""Paper-format tables and run comparison from synthetic rows."""

from tests.eval.rows import row
from waa.eval import compare_rows
from waa.eval.tables import cost_table, libero_pro_table, rates_by, robosuite_table


def _cells(table: str, label: str) -> list[str]:
    line = next(ln for ln in table.splitlines() if ln.startswith(f"| {label} "))
    return [c.strip() for c in line.strip("|").split("|")][1:]


def test_libero_pro_table_columns_and_average():
    """Pos./Task columns map to *_swap/*_task; Avg. is the mean of the split rates shown."""
    rows = [row("libero_pro/object_swap/0", i, i < 3) for i in range(4)]  # 75 %
    rows += [row("libero_pro/goal_task/2", i, i == 0) for i in range(2)]  # 50 %
    rows += [row("libero_pro/spatial_task/9", 0, False)]  # 0 %
    cells = _cells(libero_pro_table([("run", rows)]), "run")
    assert cells == ["75.0 (3/4)", "—", "—", "50.0 (1/2)", "—", "0.0 (0/1)", "41.7"]


def test_robosuite_table_rows_and_average():
    """lift / stack / restack rows with k/n and their average."""
    rows = [row("robosuite/lift", 0, True), row("robosuite/lift", 1, True), row("robosuite/restack", 0, False)]
    table = robosuite_table([("A", rows)])
    assert _cells(table, "Cube lift") == ["100.0 (2/2)"]
    assert _cells(table, "Cube stack") == ["—"]
    assert _cells(table, "Cube restack") == ["0.0 (0/1)"]
    assert _cells(table, "Average") == ["50.0"]


def test_cost_table_means_and_unreported_usage():
    """Per-episode means; tokens in thousands; unreported quantities are dashes."""
    rows = [
        row(
            "robosuite/lift",
            0,
            True,
            wall_s=100.0,
            model_calls=30,
            input_tokens=200_000,
            output_tokens=5_000,
            cost_usd=0.2,
        ),
        row(
            "robosuite/lift",
            1,
            False,
            wall_s=200.0,
            model_calls=10,
            input_tokens=100_000,
            output_tokens=1_000,
            cost_usd=0.1,
        ),
    ]
    assert _cells(cost_table([("m", rows)]), "m") == ["2", "0.1500", "20.00", "150.00", "150.00", "3.00", "5.0", "3.0"]
    scripted = _cells(cost_table([("s", [row("robosuite/lift", 0, True)])]), "s")
    assert scripted[1] == "—" and scripted[2] == "—" and scripted[3] == "10.00"


def test_compare_gives_per_split_differences_and_pairs():
    """B − A per split in points, with paired counts over the episodes both ran."""
    a = [row("robosuite/lift", i, i < 1) for i in range(2)] + [row("robosuite/stack", 0, True)]
    b = [row("robosuite/lift", i, True) for i in range(3)]
    text = compare_rows(a, b)
    lift = _cells(text, "robosuite/lift")
    assert lift[:7] == ["50.0 (1/2)", "100.0 (3/3)", "+50.0", "2", "1", "0", "1"]
    assert _cells(text, "robosuite/stack")[:3] == ["100.0 (1/1)", "—", "—"]
    assert rates_by(a)["robosuite/stack"].successes == 1


def test_skill_settings_table_orders_zero_shot_seed_evolved():
    """Runs are labelled by the library their rows recorded and shown zero-shot, seed, evolved (table 1)."""
    from waa.eval.tables import skill_setting, skill_settings_table

    seed = {"name": "seed", "version": "1", "hash": "sha256:aaaaaaaaaaaaaaaa"}
    evolved = {"name": "libero90", "version": "4", "hash": "sha256:bbbbbbbbbbbbbbbb"}
    t = "libero_pro/goal_swap/1"
    runs = [
        ("run-e", [row(t, 0, True, skills=evolved), row(t, 1, True, skills=evolved)]),
        ("run-z", [row(t, 0, False), row(t, 1, False)]),
        ("run-s", [row(t, 0, True, skills=seed), row(t, 1, False, skills=seed)]),
    ]
    assert skill_setting(runs[1][1]) == "zero-shot"
    assert skill_setting(runs[2][1]) == "seed skills (seed v1, sha256:aaaaaaaa)"
    lines = skill_settings_table(runs).splitlines()[2:]
    assert [ln.split(":")[0] for ln in lines] == [
        "| zero-shot",
        "| seed skills (seed v1, sha256",
        "| evolved skills (libero90 v4, sha256",
    ]
    assert "0.0 (0/2)" in lines[0] and "50.0 (1/2)" in lines[1] and "100.0 (2/2)" in lines[2]
    assert "By skill setting" in compare_rows(runs[1][1], runs[2][1])
