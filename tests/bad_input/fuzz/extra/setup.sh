#!/usr/bin/env bash
# The same fixtures as the first corpus (../setup.sh), in $FUZZ_DIR.
exec bash "$(dirname "${BASH_SOURCE[0]}")/../setup.sh"
