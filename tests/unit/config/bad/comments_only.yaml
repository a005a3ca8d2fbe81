# expect: the file is empty (no keys)
# a comment
# and nothing else
