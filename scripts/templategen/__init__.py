"""Offline elimination-template generation over a prime field Z_p (numpy only).

Modules:
  zp        modular linear algebra (row echelon form, rank, inverses) with int64
  poly      sparse polynomials {exponent tuple: coefficient mod p}
  template  expansion by multiplier monomials, E/R/P partition, rank
            condition (seed eqs 4-8), quotient dimension, greedy reduction
  emit      the C++ header the generic solver in cpp/radialinit/poly/ reads
  problems  one module per problem (``problems/<name>.py``), see problems/__init__.py
"""
