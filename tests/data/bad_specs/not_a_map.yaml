# expect: <document> at line 1
# a sequence at the top
- hover_model
- inner_loop
