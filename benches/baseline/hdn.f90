! Minimal hyper-dual numbers (Fike & Alonso) for the thesis-style baseline:
! a = real part, b = eps1 part, c = eps2 part, d = eps1*eps2 part.
! Only the operations the thesis's comph uses. Baseline for benchmarks only.
module hdn
  implicit none
  private
  type, public :: hyperdual
    double precision :: a, b, c, d
  end type hyperdual
  public :: operator(+), operator(-), operator(*), operator(/), operator(**), real_, dual12
  interface operator(+)
    module procedure add_hh
  end interface
  interface operator(-)
    module procedure sub_hh, neg_h
  end interface
  interface operator(*)
    module procedure mul_hh, mul_dh, mul_hd
  end interface
  interface operator(/)
    module procedure div_hh
  end interface
  interface operator(**)
    module procedure pow_hd
  end interface
contains
  elemental function add_hh(x, y) result(z)
    type(hyperdual), intent(in) :: x, y
    type(hyperdual) :: z
    z = hyperdual(x%a + y%a, x%b + y%b, x%c + y%c, x%d + y%d)
  end function
  elemental function sub_hh(x, y) result(z)
    type(hyperdual), intent(in) :: x, y
    type(hyperdual) :: z
    z = hyperdual(x%a - y%a, x%b - y%b, x%c - y%c, x%d - y%d)
  end function
  elemental function neg_h(x) result(z)
    type(hyperdual), intent(in) :: x
    type(hyperdual) :: z
    z = hyperdual(-x%a, -x%b, -x%c, -x%d)
  end function
  elemental function mul_hh(x, y) result(z)
    type(hyperdual), intent(in) :: x, y
    type(hyperdual) :: z
    z = hyperdual(x%a*y%a, x%a*y%b + x%b*y%a, x%a*y%c + x%c*y%a, &
                  x%a*y%d + x%b*y%c + x%c*y%b + x%d*y%a)
  end function
  elemental function mul_dh(s, y) result(z)
    double precision, intent(in) :: s
    type(hyperdual), intent(in) :: y
    type(hyperdual) :: z
    z = hyperdual(s*y%a, s*y%b, s*y%c, s*y%d)
  end function
  elemental function mul_hd(y, s) result(z)
    double precision, intent(in) :: s
    type(hyperdual), intent(in) :: y
    type(hyperdual) :: z
    z = hyperdual(s*y%a, s*y%b, s*y%c, s*y%d)
  end function
  elemental function inv_h(x) result(z)
    type(hyperdual), intent(in) :: x
    type(hyperdual) :: z
    double precision :: f0, f1, f2
    f0 = 1d0/x%a
    f1 = -f0*f0
    f2 = -2d0*f1*f0
    z = hyperdual(f0, f1*x%b, f1*x%c, f1*x%d + f2*x%b*x%c)
  end function
  elemental function div_hh(x, y) result(z)
    type(hyperdual), intent(in) :: x, y
    type(hyperdual) :: z
    z = mul_hh(x, inv_h(y))
  end function
  elemental function pow_hd(x, p) result(z)
    type(hyperdual), intent(in) :: x
    double precision, intent(in) :: p
    type(hyperdual) :: z
    double precision :: f0, f1, f2
    f0 = x%a**p
    f1 = p*x%a**(p - 1d0)
    f2 = p*(p - 1d0)*x%a**(p - 2d0)
    z = hyperdual(f0, f1*x%b, f1*x%c, f1*x%d + f2*x%b*x%c)
  end function
  elemental function real_(x) result(r)
    type(hyperdual), intent(in) :: x
    double precision :: r
    r = x%a
  end function
  elemental function dual12(x) result(r)
    type(hyperdual), intent(in) :: x
    double precision :: r
    r = x%d
  end function
end module hdn
