# Sourced by the bench scripts as `. "$HERE/help.sh" "$@"`: with -h or --help
# as the first argument, prints the calling script's header comment (from
# line 2 to the first line that is not a comment) and exits.
case "${1:-}" in
  -h | --help)
    sed -n '2,/^[^#]/{/^#/{s/^# \{0,1\}//;p}}' "$0"
    exit 0
    ;;
esac
