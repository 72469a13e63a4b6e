"""Tests that kill design/optimize.py mutants (tools/mutation.sh optimize)."""
