# expect: :4: unknown key 'diamter' (did you mean 'diameter'?)
length: 0.45
core_cells: 4
diamter: 0.0254
