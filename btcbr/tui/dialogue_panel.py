"""The dialogue panel: the conversation between robot and user, and the ways to answer.

Questions come in as trace records (`ask`), answers go out as a `DialoguePanel.Answered`
message: typed in the input, or a button for yes/no and choice questions, or — when no case is
similar and the robot asks for a demonstration — a multi-line teach box (one sub-task per line).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import Button, Input, RichLog, TextArea

from btcbr.dialogue import Question
from btcbr.trace import Answer, Ask, Say, as_record

YES_NO = ("yes", "no")
TEACH_HINT = ("One sub-task a line, e.g.\nMove_to_location kitchen: InvokePathPlanner, "
              "Navigation\nThen Tab and Enter (or click Teach).")


class DialoguePanel(Vertical):
    class Answered(Message):
        def __init__(self, text: str) -> None:
            super().__init__()
            self.text = text

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.border_title = "Dialogue"
        self.question: Question | None = None
        self.conversation = RichLog(wrap=True, markup=False, min_width=20, id="conversation")
        self.choices = Horizontal(id="choices")
        self.answer_box = Input(placeholder="your answer, then Enter",
                                id="answer", disabled=True)
        self.answer_box.cursor_blink = False
        self.teach_box = TextArea(id="teach", soft_wrap=True, show_line_numbers=False,
                                  placeholder=TEACH_HINT)
        self.teach_box.cursor_blink = False
        self.teach_button = Button("Teach (send demonstration)", id="teach-send", compact=True,
                                   variant="primary")
        self.teach_row = Vertical(self.teach_box, self.teach_button, id="teach-row")

    def compose(self) -> ComposeResult:
        yield self.conversation
        yield self.choices
        yield self.answer_box
        yield self.teach_row

    def on_mount(self) -> None:
        self.choices.display = False
        self.teach_row.display = False

    # -- records in ------------------------------------------------------------------------
    def add(self, record: Mapping[str, Any]) -> None:
        record = as_record(record)
        if isinstance(record, Ask):
            self.conversation.write(Text.assemble(("robot ", "bold cyan"), record.question))
        elif isinstance(record, Say):
            self.conversation.write(Text.assemble(("robot ", "cyan"), record.text))
        elif isinstance(record, Answer):
            self.conversation.write(Text.assemble(("you   ", "bold green"), record.text))

    def reset(self) -> None:
        self.conversation.clear()
        self.show_question(None)

    # -- the open question -----------------------------------------------------------------
    def show_question(self, question: Question | None) -> None:
        """Offer the right controls for `question` (None: nothing to answer)."""
        if question == self.question:
            return
        self.question = question
        self.choices.remove_children()
        options: tuple[str, ...] = ()
        if question is not None and question.kind == "yesno":
            options = YES_NO
        elif question is not None and question.choices:
            options = question.choices
        if options:
            self.choices.mount_all(
                Button(option, name=option, compact=True, classes="choice",
                       variant="success" if option == "yes" else "default")
                for option in options)
        self.choices.display = bool(options)
        demonstration = question is not None and question.kind == "demonstration"
        self.teach_row.display = demonstration
        self.answer_box.display = not demonstration
        self.answer_box.disabled = question is None or demonstration
        self.teach_box.disabled = not demonstration
        if demonstration:
            self.teach_box.text = ""
            self.teach_box.focus()
        elif question is not None:
            self.answer_box.focus()

    def _send(self, text: str) -> None:
        text = text.strip()
        if text and self.question is not None:
            self.post_message(self.Answered(text))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input is self.answer_box:
            event.stop()
            self._send(event.value)
            self.answer_box.value = ""

    def on_button_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        if event.button is self.teach_button:
            self._send(self.teach_box.text)
        elif event.button.name:
            self._send(event.button.name)
