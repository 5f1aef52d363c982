"""What the app keeps between sessions: saved sessions and the settings file."""
