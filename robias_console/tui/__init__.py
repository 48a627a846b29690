"""The Textual operator console: map, status, messages, commands, editor and replay."""
