"""Section state codes of `Result.fields["state"]` and their names (the regimes of the validation report)."""

FULL_JAMMING, HALF_SLIPPING, FULL_SLIPPING = 0, 1, 2
STATE_NAMES = {FULL_JAMMING: "full jamming", HALF_SLIPPING: "half slipping", FULL_SLIPPING: "full slipping"}
