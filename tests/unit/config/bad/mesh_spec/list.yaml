# expect: :2: the top level must be a map of keys (key: value), not a list
- diameter: 0.0254
