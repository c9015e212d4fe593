"""The monitor's Textual screens (`hmhe-console monitor`); its data comes from `console.live`."""
