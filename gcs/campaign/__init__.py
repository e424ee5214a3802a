"""``shapeshifter campaign``: many docking attempts (or missions), randomised, in parallel on Ray."""
