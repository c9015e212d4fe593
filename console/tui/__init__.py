"""The Textual console: the app, its screens, its widgets and the monitor's screens.

The only layer that imports Textual. Screens and widgets are one per module; what they show that
needs no terminal lives below (`console.render`, `console.run`, `console.live`), so it is tested
without one. Styles are `.tcss` files beside the modules that use them.
"""
