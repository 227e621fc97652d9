# expect: <document> at line 5
# a flow sequence never closed
hover_model:
  states: [x, xd
  inputs: [f]
