"""Driving the real editor window: a private Xvfb server (``xvfb``) and scripted sessions
with real xdotool input (``scripted``), for the GUI tests, the screenshots and the editor
benchmark.  Not part of the application."""
