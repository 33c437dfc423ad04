"""Render progress through tqdm: a redrawn bar on terminals and in notebooks, a few plain
lines in logs (mltcl/progress.py), and render(progress=True)."""
import io
import os

import pytest

import mltcl
from mltcl.progress import Progress

TINY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "scenes", "tiny.xml")


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_terminal_gets_one_redrawn_tqdm_bar(monkeypatch):
    import tqdm
    made = []
    real = tqdm.tqdm.__init__
    monkeypatch.setattr(tqdm.tqdm, "__init__", lambda self, *a, **k: made.append(1) or real(self, *a, **k))
    s = Terminal()
    p = Progress(stream=s)
    for i in range(1, 1001):
        p(i / 1000, 2.5e6, (1000 - i) / 100, "samples/s")
    p.close()
    assert made == [1]
    text = s.getvalue()
    assert text.count("\n") == 1 and "\r" in text          # one line, redrawn in place
    last = text.rstrip("\n").split("\r")[-1]
    assert "100.0%" in last and "2.5 Msamples/s" in last and "ETA 0.0s" in last
    # throttled: far fewer draws than the 1000 calls
    assert text.count("\r") < 100


def test_log_gets_at_most_eleven_plain_lines():
    s = io.StringIO()
    p = Progress(stream=s)
    for i in range(1, 1001):
        p(i / 1000, 1e6, 1.0, "samples/s")
    p.close()
    lines = s.getvalue().splitlines()
    assert 1 <= len(lines) <= 11 and "\r" not in s.getvalue()
    assert lines[-1].startswith("100.0%") and "1 Msamples/s" in lines[-1]


def test_disabled_progress_writes_nothing_but_keeps_the_rate():
    s = Terminal()
    p = Progress(stream=s, enabled=False)
    p(0.5, 123.0, 1.0, "mutations/s")
    p.close()
    assert s.getvalue() == "" and (p.rate, p.unit) == (123.0, "mutations/s")


def test_render_progress_true_draws_a_bar(capsys):
    img = mltcl.render(mltcl.load_scene(TINY, res=8), spp=2, progress=True)
    assert img.shape == (8, 8, 3)
    err = capsys.readouterr().err
    assert "100.0%" in err


def test_notebook_flag_without_a_kernel_falls_back_to_text():
    s = Terminal()
    p = Progress(stream=s, notebook=True)
    p(1.0, 1.0, 0.0, "samples/s")
    p.close()
    # outside Jupyter, tqdm.auto is tqdm's text bar (on stderr)
    assert p.bar is None


@pytest.mark.parametrize("bad", ["yes", 1])
def test_render_progress_must_be_callable_or_true(bad):
    with pytest.raises(mltcl.ParameterError, match="progress"):
        mltcl.render(mltcl.load_scene(TINY, res=8), spp=1, progress=bad)
