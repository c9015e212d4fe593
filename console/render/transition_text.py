"""What the participant reads between generations: the same words in every condition.

Nothing about estimation, the pool or how many robots go on (those differ between HMHE and plain
IEC), and the mean and best of their ratings only when the experimenter asks for feedback
(`protocol.feedback`). The last line says what really comes next.
"""

from __future__ import annotations

from typing import Any

# No key shortens the screen: it lasts `protocol.transition_seconds` in every condition (and
# longer only while HMHE's background runs finish, which a floor set high enough never shows).
NEXT_ROBOT = "The next robot comes in a moment."
NEXT_QUESTIONNAIRE = "A short questionnaire comes in a moment."
SESSION_END = "That was the last robot of this session."


def describe_generation(record: Any, n_generations: int, feedback: bool = False) -> str:
    """What the participant is told at the end of generation `record.generation` (a
    `GenerationRecord`, or anything with its `generation` and `ratings`); the same words in
    every condition."""
    g = int(record.generation) + 1
    ratings = [float(r) for r in record.ratings]
    lines = [f"Generation {g} of {n_generations} is complete."]
    if feedback and ratings:
        lines.append(
            f"Your {len(ratings)} ratings: mean {sum(ratings) / len(ratings):.2f}, "
            f"best {max(ratings):.2f}."
        )
    if g < n_generations:
        lines.append(f"The robots of generation {g + 1} are being made from your ratings.")
    return "\n".join(lines)
