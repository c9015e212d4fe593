"""The summary's braille line plots, in UTF-8 and in ASCII."""

from __future__ import annotations

from console.render.plot import MARKERS, Series, plot_lines
from console.render.terminal_caps import TerminalCaps

ASCII = TerminalCaps(charset="ascii", colour="none")


def _ink(row: str, marks: str = "●▲■◆") -> list[int]:
    return [i for i, ch in enumerate(row) if "\u2800" < ch <= "\u28ff" or ch in marks]


def test_plot_has_axes_ticks_legend_and_rises_with_the_data() -> None:
    lines = plot_lines([Series("mean", [0.1, 0.5, 0.9], "cyan")], 40, 10, y_min=0.0)
    text = [line.plain for line in lines]
    assert len(text) == 10 and all(len(t) <= 40 for t in text[:-1])
    assert text[0].startswith("0.9┤") and text[6].lstrip().startswith("0┤")
    assert text[-2].strip().split() == ["1", "3"]
    assert "● mean" in text[-1]
    # Rising data: ink in the top row is to the right of ink in the bottom plot row.
    top, bottom = _ink(text[0]), _ink(text[6])
    assert top and bottom and min(top) > max(bottom)


def test_each_series_has_its_own_marker_at_every_point_and_in_the_legend() -> None:
    # Without colour the two series' braille lines look alike: the markers tell them apart.
    series = [Series("mean", [0.2, 0.4, 0.6], "cyan"), Series("max", [0.5, 0.7, 0.9], "red")]
    text = "\n".join(line.plain for line in plot_lines(series, 40, 12, y_min=0.0))
    (first, _), (second, _) = MARKERS[:2]
    plot_area = text.rsplit("\n", 3)[0]
    assert plot_area.count(first) == 3 and plot_area.count(second) == 3
    assert f"{first} mean" in text and f"{second} max" in text


def test_ascii_plot_has_no_byte_past_ascii_and_keeps_its_shape() -> None:
    series = [Series("mean", [0.1, 0.5, 0.9], "cyan"), Series("max", [0.3, 0.3, 0.3], "red")]
    text = [line.plain for line in plot_lines(series, 40, 10, y_min=0.0, caps=ASCII)]
    assert all(t.isascii() for t in text)
    assert not {a for _, a in MARKERS} & set("+|-")  # no marker reads as the axis
    assert text[0].startswith("0.9+") and text[1].lstrip().startswith("|")
    assert text[-3].lstrip().startswith("+-")
    assert "o mean" in text[-1] and "^ max" in text[-1]
    # The rising series is drawn in its own character, low on the left and high on the right.
    top = [i for i, ch in enumerate(text[0]) if ch == "o"]
    bottom = [i for i, ch in enumerate(text[6]) if ch == "o"]
    assert top and bottom and min(top) > max(bottom)


def test_plot_of_nothing_or_one_point_or_flat_data_does_not_fail() -> None:
    for caps in (TerminalCaps(), ASCII):
        for y in ([], [0.5], [0.3, 0.3, 0.3], [float("nan"), 1.0]):
            lines = plot_lines([Series("s", y, "red")], 30, 6, caps=caps)
            assert len(lines) == 6
