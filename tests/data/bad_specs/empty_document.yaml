# expect: <document> at line 0
# a file with nothing but a comment: an empty document
