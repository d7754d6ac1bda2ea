"""Bundled campaign files (format: docs/campaigns.md)."""
