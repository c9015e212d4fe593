"""The participant's and experimenter's screens, one per module."""
