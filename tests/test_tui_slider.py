"""The unset-start slider on its own: no value until the participant acts, then keys and clicks."""

from __future__ import annotations

from textual import on
from textual.app import App, ComposeResult
from tui_helpers import sync

from console.tui.widgets.slider import FloatSlider


class SliderApp(App):
    def __init__(self, **kw) -> None:
        super().__init__()
        self.kw = kw
        self.messages: list[tuple[str, float | None]] = []
        self.changes: list[tuple[float, str]] = []

    def compose(self) -> ComposeResult:
        yield FloatSlider(**self.kw)

    def on_mount(self) -> None:
        self.query_one(FloatSlider).focus()

    @on(FloatSlider.Confirmed)
    def _confirmed(self, m: FloatSlider.Confirmed) -> None:
        self.messages.append(("confirmed", m.value))

    @on(FloatSlider.Changed)
    def _changed(self, m: FloatSlider.Changed) -> None:
        self.changes.append((m.value, m.key))

    @on(FloatSlider.Refused)
    def _refused(self, m: FloatSlider.Refused) -> None:
        self.messages.append(("refused", None))


@sync
async def test_keys_move_jump_and_confirm_only_once_set() -> None:
    app = SliderApp(start_seed=11)
    async with app.run_test(size=(60, 4)) as pilot:
        slider = app.query_one(FloatSlider)
        assert slider.value is None and "not set" in str(slider.render())
        await pilot.press("enter")
        assert app.messages == [("refused", None)]
        await pilot.press("right")  # the first press places the marker at its random start
        start = slider.random_start()
        assert slider.value == start and app.changes == [(start, "start")]
        await pilot.press("home", "right", "shift+left", "shift+left")
        assert slider.value == 0.03
        await pilot.press("9")
        assert slider.value == 0.9
        await pilot.press("right", "right", "right")
        assert slider.value == 1.0  # clipped at the end
        await pilot.press("home", "enter")
        assert app.messages[-1] == ("confirmed", 0.0)


@sync
async def test_a_click_places_the_marker_where_it_lands() -> None:
    app = SliderApp(low=0, high=100, step=5, fine_step=1, decimals=0)
    async with app.run_test(size=(60, 4)) as pilot:
        slider = app.query_one(FloatSlider)
        left, right = slider._bar_span()
        await pilot.click(FloatSlider, offset=(right, 0))
        assert slider.value == 100
        await pilot.click(FloatSlider, offset=((left + right) // 2, 0))
        assert 45 <= slider.value <= 55


def test_the_random_start_is_uniform_on_the_grid_and_fixed_by_its_seed() -> None:
    starts = [FloatSlider(start_seed=seed).random_start() for seed in range(2000)]
    assert starts[:50] == [FloatSlider(start_seed=seed).random_start() for seed in range(50)]
    assert all(abs(s * 100 - round(s * 100)) < 1e-9 and 0.0 <= s <= 1.0 for s in starts)
    # No anchor in the middle: each fifth of the scale gets about a fifth of the starts.
    fifths = [sum(k / 5 <= s < (k + 1) / 5 + (k == 4) for s in starts) for k in range(5)]
    assert all(330 < n < 470 for n in fifths), fifths
