# Sourced by the ensemble benchmarks. loading_rates LOG...: one line "STEPS RATE" per run that
# ended, from its "gavel: stopped at step ... (STEPS steps, RATE steps/s)" or "gavel: finished
# ..." line: its loading steps and its loading steps per second.
loading_rates() {
  grep -h "^gavel: \(stopped\|finished\).* steps/s)" "$@" |
    sed -E 's/.*\(([0-9]+) steps, ([0-9.e+]+) steps\/s\).*/\1 \2/'
}
