"""The chapters' exercises as auto-graded questions (tools/grading.py reads ``QUESTIONS``).

One module per chapter, named after it. A question's hidden tests take an independent route (a
closed form, finite differences, SciPy), as ``tests/test_exercises*.py`` does, and check the
student's function on data of their own (variants), so that a copied number does not pass.
"""
