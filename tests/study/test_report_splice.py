"""A committed study report takes its generated block from a results folder (splice_generated)."""

import pytest

from morf_drake.study.report import splice_generated


def test_splice_replaces_only_the_named_block(tmp_path):
    md = tmp_path / "r.md"
    md.write_text(
        "prose 1\n<!-- generated:a -->\nold a\n<!-- /generated:a -->\nprose 2\n"
        "<!-- generated:b -->\nold b\n<!-- /generated:b -->\n"
    )
    splice_generated(md, "a", "\n| x | 1 |\n")
    splice_generated(md, "a", "| x | 2 |")  # again: the block is replaced, not appended
    assert md.read_text() == (
        "prose 1\n<!-- generated:a -->\n| x | 2 |\n<!-- /generated:a -->\nprose 2\n"
        "<!-- generated:b -->\nold b\n<!-- /generated:b -->\n"
    )


def test_splice_needs_both_markers(tmp_path):
    md = tmp_path / "r.md"
    md.write_text("<!-- /generated:a -->\n<!-- generated:a -->\n")
    with pytest.raises(ValueError, match="needs the markers <!-- generated:a -->"):
        splice_generated(md, "a", "t")
    with pytest.raises(ValueError, match="generated:c"):
        splice_generated(md, "c", "t")
