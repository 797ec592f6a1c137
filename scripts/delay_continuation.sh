#!/bin/sh
# The delay continuation under its first name: scripts/continuation.sh with its default
# ladder (in the delays); every option is passed on. See `sh scripts/continuation.sh --help`.
exec sh "$(dirname "$0")/continuation.sh" "$@"
