# A careful operator (`--pilot careful`): slower, looks further ahead, keeps more room,
# steadier hands. Succeeds unassisted in both arenas on most seeds.
type: operator
speed: 1.2
lookahead: 4.0
lookahead_spread: 0.3
margin: 0.4
margin_spread: 0.05
stick_noise: 0.1
reaction_time: 0.2
