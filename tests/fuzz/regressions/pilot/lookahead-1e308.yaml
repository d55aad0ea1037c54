type: operator
lookahead: 1e308
