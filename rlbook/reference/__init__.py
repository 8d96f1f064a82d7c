"""Plain single-run versions of the book's boxed algorithms: read these to learn.

Each function is the boxed pseudocode of one algorithm, written as a loop over steps of one
run, with the section of the book in its docstring. They import nothing but numpy and the
data model, so a student can read one file. The fast versions (``rl.td.sarsa`` and the rest,
batched over runs) are tested against them; run those for speed.
"""
