# Table of contents. tools/execute_chapters.py executes the notebooks listed here
# in this order (the root page, which summarises the others, last).
format: jb-book
root: book/index
parts:
  - caption: Background
    chapters:
      - file: book/mdp
  - caption: Finding sub-goals
    chapters:
      - file: book/locally_linear
      - file: book/gmm_proof
      - file: book/feedback_controllers
      - file: book/tsc
  - caption: Rewards over the augmented state
    chapters:
      - file: book/augmentation
      - file: book/maxent_irl
  - caption: Experiments
    chapters:
      - file: book/motion_planning
      - file: book/parking
      - file: book/parking_sweeps
      - file: book/acrobot
      - file: book/maze_two_rooms
      - file: book/pinball
  - caption: Results
    chapters:
      - file: book/summary
  - caption: Beyond the paper
    chapters:
      - file: book/composite_tasks
  - caption: Back matter
    chapters:
      - file: book/references
