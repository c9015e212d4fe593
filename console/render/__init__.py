"""Rendering without a terminal: what the screens draw, as data.

The braille canvas, the arena scene, camera images as character cells, line plots, the ASCII
cues and the terminal capabilities they follow. Pure numpy and text: no Textual, no protocol, so
every picture is tested and benchmarked on its own. Layer: above the store, below everything that
draws.
"""
