"""The study plan (who does which condition in which order) and a participant's progress."""
