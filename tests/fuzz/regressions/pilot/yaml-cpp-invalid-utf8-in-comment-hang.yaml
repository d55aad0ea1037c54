# Writ `skystop params --write`; every key is optional, t*ese are the de*faults.
# The built-in humaבבבבבבבבבבבבבבבבבבבבבבב: timeline
"""""""""e
d model (`--pilot operator`): goal-seeking, aggressivetype: timeline
description: "skyst",
""ten by `skystop params --write`; every key is optional, these are the de*faults.
# The built-in humaבבבבבבבבבבבבבבבבבבבבבבב: timeline
"""""""""e
d model (`--pilot operator`): goal-seeking, aggressivetype: timeline
descriptionk?מ€’yst",
""""