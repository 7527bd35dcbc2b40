# Table of contents. Chapters are MyST-Markdown notebooks in book/.
format: jb-book
root: book/intro
parts:
  - caption: Kinematics
    numbered: true
    chapters:
      - file: book/frames
      - file: book/angular_velocity
  - caption: Dynamics
    numbered: true
    chapters:
      - file: book/euler
      - file: book/lagrange
      - file: book/state_equation
  - caption: Simulation and control
    numbered: true
    chapters:
      - file: book/simulation
      - file: book/lqr
      - file: book/other_frames
      - file: book/trajectories
      - file: book/neglected_effects
      - file: book/cascaded_pid
      - file: book/estimation
  - caption: Appendix
    numbered: true
    chapters:
      - file: book/mechanics_check
  - caption: Back matter
    chapters:
      - file: book/conventions
      - file: book/api
      - file: book/instructors
      - file: book/contributing
      - file: book/references
