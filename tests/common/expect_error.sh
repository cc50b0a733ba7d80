# Sourced by the command-line tests: fail MESSAGE, and expect_error PATTERN ARGS... which runs
# "$cabsim" ARGS... (in "$dir") and requires exit 2 with exactly one line on stderr matching
# PATTERN, in the project's words (never the JSON library's), within 60 s.
fail() { echo "FAIL: $*"; exit 1; }

expect_error() {  # expect_error PATTERN ARGS...   (a hang is a failure: 60 s at most)
  local pattern="$1"; shift
  timeout 60 "$cabsim" "$@" >"$dir/out" 2>"$dir/err"
  local rc=$?
  [ $rc -ne 124 ] || fail "'$*' hung (killed after 60 s)"
  [ $rc -eq 2 ] || fail "'$*' exited $rc, expected 2 ($(head -c 500 "$dir/err"))"
  [ "$(wc -l <"$dir/err")" -eq 1 ] || fail "'$*' printed more than one error line: $(head -c 500 "$dir/err")"
  grep -q -- "$pattern" "$dir/err" || fail "'$*' error '$(head -c 500 "$dir/err")' lacks '$pattern'"
  ! grep -q "json.exception" "$dir/err" || fail "'$*' answered with the JSON library's text: $(cat "$dir/err")"
}
