"""The dataset card's figures and text."""

from waa.train.card import card_markdown, card_stats


def row(split, tool, episode, tokens, recovery=""):
    return {"split": split, "tool": tool, "episode": episode, "tokens": tokens, "user_chars": 10, "recovery": recovery}


def source(episode, used=True, privileged=False, pilot="scripted"):
    return {
        "episode": episode,
        "task": "robosuite/lift",
        "init": 0,
        "pilot": pilot,
        "split": "train",
        "used": used,
        "kept": 2 if used else 0,
        "privileged": privileged,
        "dropped": {"refused": 1},
        "reason": None if used else "not a successful finished episode",
    }


def test_counts_per_split_and_tool():
    """Examples, episodes, tools, recovery and token lengths are counted per split."""
    rows = [
        row("train", "close_gripper", "e1", 100),
        row("train", "detect_region", "e1", 300, "empty_grasp"),
        row("ood", "close_gripper", "e2", 200),
    ]
    stats = card_stats(
        rows,
        [source("e1", privileged=True), source("e2", pilot="human"), source("e3", used=False)],
        {"keep_reasoning": False, "review": None, "in_domain": "0-24"},
    )
    train = stats["splits"]["train"]
    assert (train["examples"], train["episodes"], train["recovery_examples"]) == (2, 1, 1)
    assert train["per_tool"] == {"close_gripper": 1, "detect_region": 1}
    assert (train["tokens"]["min"], train["tokens"]["max"]) == (100, 300)
    assert stats["privileged_episodes"] == 1 and stats["pilots"] == {"scripted": 1, "human": 1}
    assert stats["dropped_turns"] == {"refused": 3} and len(stats["skipped_episodes"]) == 1
    text = card_markdown("waa_pilot", stats)
    assert "**Privileged:** 1 of 2" in text and "skipped: not a successful finished episode" in text


def test_review_section_lists_each_segment_with_default_and_decision():
    """Each segment is a row with its default and why, its decision and who made it, and whether it is in."""
    segment = {
        "id": "empty_grasp-t004-abc",
        "kind": "empty_grasp",
        "episode": "e1",
        "turns": [{"turn": 4, "role": "opens"}, {"turn": 5, "role": "example"}, {"turn": 6, "role": "example"}],
        "default": "accept",
        "why": "resolved in 2 turn(s)",
        "decision": "reject",
        "decided_by": "person",
        "note": "hand slips",
    }
    review = {"segments": [segment], "applied": [], "unknown_decisions": ["other"]}
    stats = card_stats(
        [row("train", "close_gripper", "e1", 100)],
        [source("e1")],
        {"keep_reasoning": False, "review": None, "in_domain": "0-24"},
        review,
        {"previous_intent_lines": 3},
    )
    text = card_markdown("waa_pilot", stats)
    assert "| empty_grasp-t004-abc | empty_grasp | e1 | 5, 6 | accept — resolved in 2 turn(s) | reject (person)" in text
    assert "hand slips | no |" in text and "1 segment(s) not in these traces" in text
    assert "INTENT lines removed from the user text: 3" in text
