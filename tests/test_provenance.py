"""Provenance without ROS: the software version carries the commit and a +dirty flag exactly
when tracked files differ from it; the recorder's sequence-number streams count the loss of
several publishers on one topic (lauv_bringup.core.sequence)."""
from __future__ import annotations

import subprocess

import pytest

from lauv_bringup import provenance
from lauv_bringup.core.sequence import SequenceStreams

pytestmark = pytest.mark.unit


def _git(root, *args):
    subprocess.run(["git", "-C", str(root), *args], check=True, capture_output=True,
                   env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
                        "GIT_COMMITTER_EMAIL": "t@t", "PATH": "/usr/bin:/bin", "HOME": str(root)})


def test_dirty_flag(tmp_path, monkeypatch):
    _git(tmp_path, "init", "-q")
    (tmp_path / "a.py").write_text("x = 1\n")
    _git(tmp_path, "add", "a.py")
    _git(tmp_path, "commit", "-q", "-m", "a")
    rev = subprocess.run(["git", "-C", str(tmp_path), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True).stdout.strip()
    monkeypatch.setattr(provenance, "source_checkout", lambda: tmp_path)
    base = provenance.software_version()
    assert base.endswith(f"+g{rev}") and "dirty" not in base
    (tmp_path / "new_untracked.txt").write_text("not source\n")
    assert provenance.software_version() == base            # untracked files do not count
    (tmp_path / "a.py").write_text("x = 2\n")
    assert provenance.software_version() == base + "+dirty"
    monkeypatch.setattr(provenance, "source_checkout", lambda: None)   # installed copy
    assert "+g" not in provenance.software_version()


def _feed(tracker, seqs, n_pub):
    return sum(tracker.observe(s, lambda: n_pub)[0] for s in seqs)


def test_one_publisher_is_the_plain_gap_count():
    t = SequenceStreams()
    assert _feed(t, [5, 6, 7, 10, 11, 20], 1) == 2 + 8     # first number 5: not loss
    assert t.opened == 1


def test_two_interleaved_publishers_far_apart_no_loss():
    t = SequenceStreams()
    seqs = []
    for k in range(200):
        seqs += [5001 + k, 1 + k]
    assert _feed(t, seqs, 2) == 0 and t.opened == 2


def test_two_publishers_with_losses_total_exact():
    t = SequenceStreams()
    a = list(range(100, 200)) + list(range(3100, 3200))     # A lost 200..3099
    b = list(range(1, 101)) + list(range(2000, 2100))       # B lost 101..1999
    seqs = [x for pair in zip(a, b) for x in pair]
    assert _feed(t, seqs, 2) == (3100 - 200) + (2000 - 101)


def test_publisher_replaced_is_forgotten_not_lost():
    t = SequenceStreams()
    assert _feed(t, range(1, 500), 1) == 0
    # the publisher left, a new one came (its own numbering from 1), then lost 10
    assert _feed(t, range(1, 50), 1) == 0
    assert _feed(t, range(60, 70), 1) == 10
