# The trained operator (`--pilot trained`): the calibrated human-like operator model (the
# same parameters as operator.yaml, the same per-seed variation: with no stop it flies exactly
# as `--pilot operator` does), but held by the safety net it does what the trainee guidance
# teaches: it centres the sticks while the banner says "release the sticks", then pushes
# (at recovery_speed_fraction of its speed) the accepted arrow nearest the way to its goal.
# `--set operator.KEY=V` applies to it as to the operator. See docs/guidance.md.
type: trained
