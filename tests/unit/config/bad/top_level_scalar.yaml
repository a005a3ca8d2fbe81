# expect: :2: the top level must be a map of keys (key: value), not the value 'just some words'
just some words
