# Legendre basis, piecewise polynomials, Bernstein forms and exact scaling: pure maths.
snapplan_add_library(snapplan_polynomial
  SOURCES
    src/legendre_basis.cpp
    src/piecewise_polynomial.cpp
    src/bernstein.cpp
    src/polynomial_scaling.cpp
    src/monomial.cpp
  PUBLIC_DEPENDS Eigen3::Eigen)
