# Sourced by the end-to-end tests: whether the host kept the latency that the timing goals of
# the control side presume. A snapshot goes stale at 0.15 s (the controller's default
# stale_after, docs/configuration.md); a host whose snapshots reach the target later than that
# puts it in STALE by design, so TRACKING-share and recovery-time goals are held only when the
# target's capture → use p99 is under it, and printed otherwise.
#
# capture_to_use_p99 TARGET_OUT: the p99 [ms] of imp-target's "capture→use" exit line (empty
#   when there is none).
# kept_stale_latency P99_MS: succeeds when P99_MS is under 150 (an empty value fails).
capture_to_use_p99() {
  sed -n 's/.*capture→use .* p99=\([0-9.]*\) ms.*/\1/p' "$1"
}
kept_stale_latency() {
  awk -v p="${1:-999}" 'BEGIN { exit !(p < 150) }'
}
