"""Files written whole: the old file or none, never part of one, and no litter when a write fails."""

from __future__ import annotations

import pytest

from lpbench_core.errors import UserError
from lpbench_core.whole_files import write_text_whole, write_whole


def test_a_write_replaces_the_file_and_makes_its_folder(tmp_path):
    target = tmp_path / "new" / "page.html"
    write_text_whole(target, "één")
    write_text_whole(target, "two")
    assert target.read_text(encoding="utf-8") == "two"
    assert [p.name for p in target.parent.iterdir()] == ["page.html"]


def test_a_writer_that_fails_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "page.html"
    target.write_text("the old one")

    def half(file):
        file.write(b"half of the new")
        raise RuntimeError("the writer broke")

    with pytest.raises(RuntimeError, match="the writer broke"):
        write_whole(target, half)
    assert target.read_text() == "the old one"
    assert [p.name for p in tmp_path.iterdir()] == ["page.html"]


def test_a_failed_write_removes_the_folder_it_made_and_says_why_in_one_line(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(UserError, match=r"^cannot write .*/file/sub/page.html: Not a directory$"):
        write_text_whole(tmp_path / "file" / "sub" / "page.html", "x")

    def broken(file):
        raise OSError(28, "No space left on device")

    with pytest.raises(UserError, match=r"^cannot write .*/made/page.html: No space left on device$"):
        write_whole(tmp_path / "made" / "page.html", broken)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
