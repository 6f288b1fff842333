"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""





def test_progress_ends_at_the_total_and_writes_whole_lines_when_redirected():
    import io

    from f2f_track.app.progress import Progress as _Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    log = io.StringIO()  # redirected: no carriage returns, one line per label, at its end
    bar = _Progress(stream=log)
    for j in range(0, 148, 30):
        bar("rendered", j, 148)
    bar("tracked", 0)
    bar("tracked", 50)
    bar.end(77)
    assert log.getvalue().splitlines() == ["  rendered   [##############################] 148/148 frames",
                                           "  tracked    77 frames"]  # fmt: skip
    tty = Tty()
    bar = _Progress(stream=tty)
    for j in range(0, 148, 30):
        bar("rendered", j, 148)
    bar.end()
    shown = tty.getvalue()  # tqdm's bar, redrawn in place, closed at the total
    assert "\r" in shown and "rendered" in shown and "148/148" in shown.splitlines()[-1] and shown.endswith("\n")
