"""Recording sessions to MCAP and replaying them: see docs/recordings.md.

Modules: channels (topics, JSON Schemas), codec (exact JSON), foxglove (Foxglove messages),
writer (Recorder), reader (read_recording), check (replay check, re-simulation), summary
(robias info), golden (the golden recordings).
"""
