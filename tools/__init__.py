"""Maintenance scripts (documentation generation); not part of the installed package."""
