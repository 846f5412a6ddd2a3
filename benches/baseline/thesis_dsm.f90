! Baseline for the benchmarks only (not part of the library): a plain Fortran
! implementation of the thesis's module dsm (Chen, Appendix B), written from
! the OCR'd listing with its formulas and loop structure kept: straight loops
! over bonds and dihedrals (compev), the per-entry hyper-dual Hessian (comph:
! one element-energy evaluation per Hessian entry, 36 per bond and 144 per
! dihedral, dense ndof x ndof output), and the central-difference Hessian
! (comphdiff, eps0 = 1d-5, work arrays as automatic arrays on the stack).
! The module is renamed thesis_dsm so it cannot be confused with ours.
! In comph, the listing's dead force temporaries (fga, dtfx, ...) are left
! out: they do not change the Hessian and only make the baseline slower.
module thesis_dsm
  implicit none
  double precision, allocatable, private :: bondlist(:,:), ks(:), r0(:), &
       dihedrallist(:,:), kb(:), phi0(:)
  integer, private :: nbondlist, nbondtype, ndihedrallist, ndihedraltype
  integer :: ndof
contains
  subroutine init(blist, dlist, S, r0_, B, phi0_, nnode)
    integer, intent(in) :: blist(:,:), dlist(:,:), nnode
    double precision, intent(in) :: S(:), r0_(:), B(:), phi0_(:)
    nbondlist = size(blist, 1)
    nbondtype = size(r0_)
    ndihedrallist = size(dlist, 1)
    ndihedraltype = size(phi0_)
    if (allocated(bondlist)) deallocate(bondlist, ks, r0, dihedrallist, kb, phi0)
    allocate(bondlist(nbondlist,3), ks(nbondtype), r0(nbondtype))
    allocate(dihedrallist(ndihedrallist,5), kb(ndihedraltype), phi0(ndihedraltype))
    bondlist = blist
    ks = S * (sqrt(3d0)/4d0)
    r0 = r0_
    dihedrallist = dlist
    kb = B * (2d0/sqrt(3d0))
    phi0 = phi0_
    ndof = 3*nnode
  end subroutine init

  subroutine compev(x, e, v)
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: e, v(ndof)
    integer :: n, i1, i2, i3, i4, bondtype, dihedraltype
    double precision :: delx, dely, delz, rsq, r, dr, rk, fbond, &
         vb1x, vb1y, vb1z, vb2x, vb2y, vb2z, vb2xm, vb2ym, vb2zm, vb3x, &
         vb3y, vb3z, ax, ay, az, bx, by, bz, rasq, rbsq, rgsq, rg, &
         rginv, ra2inv, rb2inv, rabinv, c, s, p, ddf1, df1, sin_shift, &
         cos_shift, fg, hg, fga, hgb, gaa, gbb, dtfx, dtfy, dtfz, dtgx, &
         dtgy, dtgz, dthx, dthy, dthz, df, sx2, sy2, sz2, f1x, f1y, f1z, &
         f2x, f2y, f2z, f3x, f3y, f3z, f4x, f4y, f4z
    e = 0d0
    v = 0d0
    ! Stretching energy and gradient
    do n = 1, nbondlist
      i1 = bondlist(n,1)
      i2 = bondlist(n,2)
      bondtype = bondlist(n,3)
      delx = x(3*i1-2) - x(3*i2-2)
      dely = x(3*i1-1) - x(3*i2-1)
      delz = x(3*i1) - x(3*i2)
      rsq = delx*delx + dely*dely + delz*delz
      r = sqrt(rsq)
      dr = r - r0(bondtype)
      rk = ks(bondtype) * dr
      if (r > 0d0) then
        fbond = -2d0*rk/r
      else
        fbond = 0d0
      endif
      e = e + rk*dr
      v(3*i1-2) = v(3*i1-2) - delx*fbond
      v(3*i1-1) = v(3*i1-1) - dely*fbond
      v(3*i1) = v(3*i1) - delz*fbond
      v(3*i2-2) = v(3*i2-2) + delx*fbond
      v(3*i2-1) = v(3*i2-1) + dely*fbond
      v(3*i2) = v(3*i2) + delz*fbond
    enddo
    ! Bending energy and gradient
    do n = 1, ndihedrallist
      i1 = dihedrallist(n,1)
      i2 = dihedrallist(n,2)
      i3 = dihedrallist(n,3)
      i4 = dihedrallist(n,4)
      dihedraltype = dihedrallist(n,5)
      vb1x = x(3*i1-2) - x(3*i2-2)
      vb1y = x(3*i1-1) - x(3*i2-1)
      vb1z = x(3*i1) - x(3*i2)
      vb2x = x(3*i3-2) - x(3*i2-2)
      vb2y = x(3*i3-1) - x(3*i2-1)
      vb2z = x(3*i3) - x(3*i2)
      vb2xm = -vb2x
      vb2ym = -vb2y
      vb2zm = -vb2z
      vb3x = x(3*i4-2) - x(3*i3-2)
      vb3y = x(3*i4-1) - x(3*i3-1)
      vb3z = x(3*i4) - x(3*i3)
      ax = vb1y*vb2zm - vb1z*vb2ym
      ay = vb1z*vb2xm - vb1x*vb2zm
      az = vb1x*vb2ym - vb1y*vb2xm
      bx = vb3y*vb2zm - vb3z*vb2ym
      by = vb3z*vb2xm - vb3x*vb2zm
      bz = vb3x*vb2ym - vb3y*vb2xm
      rasq = ax*ax + ay*ay + az*az
      rbsq = bx*bx + by*by + bz*bz
      rgsq = vb2xm*vb2xm + vb2ym*vb2ym + vb2zm*vb2zm
      rg = sqrt(rgsq)
      rginv = 0d0
      ra2inv = 0d0
      rb2inv = 0d0
      if (rg > 0d0) rginv = 1d0/rg
      if (rasq > 0d0) ra2inv = 1d0/rasq
      if (rbsq > 0d0) rb2inv = 1d0/rbsq
      rabinv = sqrt(ra2inv*rb2inv)
      c = (ax*bx + ay*by + az*bz)*rabinv
      s = rg*rabinv*(ax*vb3x + ay*vb3y + az*vb3z)
      if (c > 1d0) c = 1d0
      if (c < -1d0) c = -1d0
      p = 1d0
      ddf1 = 0d0
      df1 = 0d0
      ddf1 = p*c - df1*s
      df1 = p*s + df1*c
      p = ddf1
      cos_shift = cos(phi0(dihedraltype))
      sin_shift = sin(phi0(dihedraltype))
      p = p*cos_shift + df1*sin_shift
      df1 = df1*cos_shift - ddf1*sin_shift
      df1 = -1d0*df1
      p = p + 1d0
      fg = vb1x*vb2xm + vb1y*vb2ym + vb1z*vb2zm
      hg = vb3x*vb2xm + vb3y*vb2ym + vb3z*vb2zm
      fga = fg*ra2inv*rginv
      hgb = hg*rb2inv*rginv
      gaa = -ra2inv*rg
      gbb = rb2inv*rg
      dtfx = gaa*ax
      dtfy = gaa*ay
      dtfz = gaa*az
      dtgx = fga*ax - hgb*bx
      dtgy = fga*ay - hgb*by
      dtgz = fga*az - hgb*bz
      dthx = gbb*bx
      dthy = gbb*by
      dthz = gbb*bz
      e = e + kb(dihedraltype)*p
      df = -kb(dihedraltype)*df1
      sx2 = df*dtgx
      sy2 = df*dtgy
      sz2 = df*dtgz
      f1x = df*dtfx
      f1y = df*dtfy
      f1z = df*dtfz
      f2x = sx2 - f1x
      f2y = sy2 - f1y
      f2z = sz2 - f1z
      f4x = df*dthx
      f4y = df*dthy
      f4z = df*dthz
      f3x = -sx2 - f4x
      f3y = -sy2 - f4y
      f3z = -sz2 - f4z
      v(3*i1-2) = v(3*i1-2) - f1x
      v(3*i1-1) = v(3*i1-1) - f1y
      v(3*i1) = v(3*i1) - f1z
      v(3*i2-2) = v(3*i2-2) - f2x
      v(3*i2-1) = v(3*i2-1) - f2y
      v(3*i2) = v(3*i2) - f2z
      v(3*i3-2) = v(3*i3-2) - f3x
      v(3*i3-1) = v(3*i3-1) - f3y
      v(3*i3) = v(3*i3) - f3z
      v(3*i4-2) = v(3*i4-2) - f4x
      v(3*i4-1) = v(3*i4-1) - f4y
      v(3*i4) = v(3*i4) - f4z
    enddo
  end subroutine compev

  subroutine comph(x, h)
    use hdn
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: h(ndof,ndof)
    integer :: n, i1, i2, i3, i4, i, j, bondtype, dihedraltype, idx6(6), idx12(12)
    type(hyperdual) :: x6(6), x12(12), x6mod(6), x12mod(12), e, delx, dely, delz, rsq, &
         r, r0hdn, dr, kshdn, rk, vb1x, vb1y, vb1z, vb2x, vb2y, vb2z, &
         vb2xm, vb2ym, vb2zm, vb3x, vb3y, vb3z, ax, ay, az, bx, by, bz, &
         rasq, rbsq, rgsq, rg, rginv, ra2inv, rb2inv, rabinv, c, s, p, &
         ddf1, df1, sin_shift, cos_shift, kbhdn
    double precision :: h6(6,6), h12(12,12)
    type(hyperdual), parameter :: zero = hyperdual(0d0,0d0,0d0,0d0), &
         one = hyperdual(1d0,0d0,0d0,0d0)
    h = 0d0
    ! Hessian of stretching energy
    do n = 1, nbondlist
      i1 = bondlist(n,1)
      i2 = bondlist(n,2)
      bondtype = bondlist(n,3)
      idx6 = [3*i1-2, 3*i1-1, 3*i1, 3*i2-2, 3*i2-1, 3*i2]
      do i = 1, 6
        x6(i) = hyperdual(x(idx6(i)),0d0,0d0,0d0)
      enddo
      do i = 1, 6
        do j = 1, 6
          x6mod = x6
          x6mod(i) = x6mod(i) + hyperdual(0d0,1d0,0d0,0d0)
          x6mod(j) = x6mod(j) + hyperdual(0d0,0d0,1d0,0d0)
          delx = x6mod(1) - x6mod(4)
          dely = x6mod(2) - x6mod(5)
          delz = x6mod(3) - x6mod(6)
          rsq = delx*delx + dely*dely + delz*delz
          r = rsq**(1d0/2d0)
          r0hdn = hyperdual(r0(bondtype),0d0,0d0,0d0)
          dr = r - r0hdn
          kshdn = hyperdual(ks(bondtype),0d0,0d0,0d0)
          rk = kshdn*dr
          e = rk*dr
          h6(i,j) = dual12(e)
        enddo
      enddo
      h(idx6,idx6) = h(idx6,idx6) + h6
    enddo
    ! Hessian of bending energy
    do n = 1, ndihedrallist
      i1 = dihedrallist(n,1)
      i2 = dihedrallist(n,2)
      i3 = dihedrallist(n,3)
      i4 = dihedrallist(n,4)
      dihedraltype = dihedrallist(n,5)
      idx12 = [3*i1-2, 3*i1-1, 3*i1, 3*i2-2, 3*i2-1, 3*i2, 3*i3-2, 3*i3-1, 3*i3, &
           3*i4-2, 3*i4-1, 3*i4]
      do i = 1, 12
        x12(i) = hyperdual(x(idx12(i)),0d0,0d0,0d0)
      enddo
      do i = 1, 12
        do j = 1, 12
          x12mod = x12
          x12mod(i) = x12mod(i) + hyperdual(0d0,1d0,0d0,0d0)
          x12mod(j) = x12mod(j) + hyperdual(0d0,0d0,1d0,0d0)
          vb1x = x12mod(1) - x12mod(4)
          vb1y = x12mod(2) - x12mod(5)
          vb1z = x12mod(3) - x12mod(6)
          vb2x = x12mod(7) - x12mod(4)
          vb2y = x12mod(8) - x12mod(5)
          vb2z = x12mod(9) - x12mod(6)
          vb2xm = -vb2x
          vb2ym = -vb2y
          vb2zm = -vb2z
          vb3x = x12mod(10) - x12mod(7)
          vb3y = x12mod(11) - x12mod(8)
          vb3z = x12mod(12) - x12mod(9)
          ax = vb1y*vb2zm - vb1z*vb2ym
          ay = vb1z*vb2xm - vb1x*vb2zm
          az = vb1x*vb2ym - vb1y*vb2xm
          bx = vb3y*vb2zm - vb3z*vb2ym
          by = vb3z*vb2xm - vb3x*vb2zm
          bz = vb3x*vb2ym - vb3y*vb2xm
          rasq = ax*ax + ay*ay + az*az
          rbsq = bx*bx + by*by + bz*bz
          rgsq = vb2xm*vb2xm + vb2ym*vb2ym + vb2zm*vb2zm
          rg = rgsq**(1d0/2d0)
          rginv = zero
          ra2inv = zero
          rb2inv = zero
          if (real_(rg) > 0d0) rginv = one/rg
          if (real_(rasq) > 0d0) ra2inv = one/rasq
          if (real_(rbsq) > 0d0) rb2inv = one/rbsq
          rabinv = (ra2inv*rb2inv)**(1d0/2d0)
          c = (ax*bx + ay*by + az*bz)*rabinv
          s = rg*rabinv*(ax*vb3x + ay*vb3y + az*vb3z)
          if (real_(c) > 1d0) c%a = 1d0
          if (real_(c) < -1d0) c%a = -1d0
          p = one
          ddf1 = zero
          df1 = zero
          ddf1 = p*c - df1*s
          df1 = p*s + df1*c
          p = ddf1
          cos_shift = hyperdual(cos(phi0(dihedraltype)),0d0,0d0,0d0)
          sin_shift = hyperdual(sin(phi0(dihedraltype)),0d0,0d0,0d0)
          p = p*cos_shift + df1*sin_shift
          df1 = df1*cos_shift - ddf1*sin_shift
          df1 = -df1
          p = p + one
          kbhdn = hyperdual(kb(dihedraltype),0d0,0d0,0d0)
          e = kbhdn*p
          h12(i,j) = dual12(e)
        enddo
      enddo
      h(idx12,idx12) = h(idx12,idx12) + h12
    enddo
  end subroutine comph

  subroutine comphdiff(x, h)
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: h(ndof,ndof)
    double precision :: v1(ndof), v2(ndof), dx(ndof), etmp
    double precision, parameter :: eps0 = 1d-5
    integer :: i
    do i = 1, ndof
      dx = 0d0
      dx(i) = eps0
      call compev(x-dx, etmp, v1)
      call compev(x+dx, etmp, v2)
      h(:,i) = (v2-v1)/(2d0*eps0)
    enddo
  end subroutine comphdiff
end module thesis_dsm
