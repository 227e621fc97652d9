# included by ../hover_model_file_bad.yaml: A is 2 x 3 for 2 states
hover_model:
  states: [x, xd]
  inputs: [f]
  A: [[0, 1, 0], [0, -1, 0]]
  outputs: [xd]
  B:
    - [0]
    - [1]
