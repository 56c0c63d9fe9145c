"""Test-time enhancements: untrap helper, dynamic goal selection, remapping mask."""
