"""Number fields that take what is typed: every numeric field of the editor is made here.

The editor's numbers (a keyframe's duration, the export's fps and size) used to be applied
on every keystroke or only on Enter: typing 45 into a duration applied 4, which rebuilt the
timeline's cards and took the field away (the 5 was lost); a value typed into fps and left
with a click was dropped.  A field made here applies its value once, when it is left -- Enter,
Tab or a click elsewhere (Dear PyGui's "deactivated after edit") -- never while it is typed in;
a click selects the whole number, so typing replaces it; Escape gives the old value back; text
that is no number puts the shown value back.  While a field has the keyboard the window's
shortcuts leave the keys to it (``typing``) and a redraw does not overwrite it (``show``).

Sliders (the mixer's weights) are their own fields: Ctrl+click types into one and each keystroke
moves it, which Dear PyGui does without rebuilding anything; ``watch`` only tells ``typing``
about them, so Delete or Space typed there stays in the slider.
"""

from __future__ import annotations

import math
from typing import Callable


class NumberFields:
    """Makes the editor's number fields and knows whether one of them has the keyboard."""

    def __init__(self, dpg):
        self.dpg = dpg
        self._apply: dict[int, Callable] = {}
        self._shown: dict[int, float] = {}
        self._format: dict[int, str] = {}
        self._integer: dict[int, bool] = {}
        self._watched: set[int] = set()
        with dpg.item_handler_registry() as self._handlers:
            dpg.add_item_deactivated_after_edit_handler(callback=lambda sender, item: self._left(item))

    def add(self, value: float, apply: Callable, number_format: str = "%.2f", integer: bool = False,
            **options) -> int:
        """A field showing ``value`` (``number_format``); ``apply(number)`` hears a new number when
        the field is left.  ``options`` go to Dear PyGui's ``add_input_text`` (width, tag, parent…)."""
        dpg = self.dpg
        item = dpg.add_input_text(default_value=number_format % value, decimal=True, auto_select_all=True,
                                  **options)
        dpg.bind_item_handler_registry(item, self._handlers)
        self._apply[item], self._shown[item] = apply, value
        self._format[item], self._integer[item] = number_format, integer
        return item

    def watch(self, item: int) -> None:
        """A widget typed into some other way (a slider): its keys are its own while it is active."""
        self._watched.add(item)

    def show(self, item: int, value: float) -> None:
        """The field shows ``value`` -- unless it is being typed into."""
        if self.dpg.is_item_active(item):
            return
        if value != self._shown.get(item) or self.dpg.get_value(item) != self._format[item] % value:
            self.dpg.set_value(item, self._format[item] % value)
        self._shown[item] = value

    def value(self, text: str) -> float | None:
        """The number typed (None if the text is none)."""
        try:
            number = float(text.strip())
        except ValueError:
            return None
        return number if math.isfinite(number) else None

    def _left(self, item: int) -> None:
        """The field was left after an edit: its number applied, or the shown value put back."""
        if item not in self._apply or not self.dpg.does_item_exist(item):
            return
        shown = self._shown[item]
        number = self.value(self.dpg.get_value(item))
        if number is not None and self._integer[item]:
            number = int(number) if number.is_integer() else None
        if number is None or number == shown:
            self.dpg.set_value(item, self._format[item] % shown)
            return
        self._shown[item] = number            # until the editor's state says otherwise (``show``)
        self._apply[item](number)

    def forget_missing(self) -> None:
        """Drop the fields that were deleted (a timeline's cards rebuilt)."""
        for item in [i for i in self._apply if not self.dpg.does_item_exist(i)]:
            for table in (self._apply, self._shown, self._format, self._integer):
                table.pop(item, None)
        self._watched = {i for i in self._watched if self.dpg.does_item_exist(i)}

    def typing(self) -> bool:
        """Whether one of these fields has the keyboard (plain keys are not shortcuts then)."""
        is_active = self.dpg.is_item_active
        return any(is_active(i) for i in self._apply) or any(is_active(i) for i in self._watched)
