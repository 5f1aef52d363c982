"""Files pvt writes and reads back: atomic writes, and products cached by content."""
