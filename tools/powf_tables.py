# The tables LN_C and EXP2 of src/contact/scm/powf.rs, computed at 200 bits with mpmath
# (pip install mpmath; python3 tools/powf_tables.py prints them as Rust). The unit tests in
# powf.rs check the tables against libm and EXP2 against itself in double-double arithmetic.
from mpmath import mp, mpf, log, exp, ldexp, nint, nstr
mp.prec = 200

def f64(x):
    # correctly rounded to f64 (via a 60-digit decimal string; Python's float() rounds correctly)
    return float(mp.nstr(x, 60))

LN2_HI = 0.6931471803691238  # fdlibm's, a multiple of 2^-32
assert float.hex(LN2_HI) == '0x1.62e42fee00000p-1'

ln_rows = []
for i in range(128):
    c = mpf(257 + 2 * i) / 256
    assert f64(c) == (257 + 2 * i) / 256
    l = log(c)
    hi_int = int(nint(ldexp(l, 32)))
    hi = hi_int / 2**32  # exact in f64 (hi_int < 2^32)
    assert mpf(hi) == ldexp(mpf(hi_int), -32)
    lo = f64(l - mpf(hi))
    err = abs(mpf(hi) + mpf(lo) - l)
    assert err <= mpf(2)**-87, (i, err)  # half an ulp of lo (|lo| < 2^-33)
    assert abs(lo) <= 2**-33
    ln_rows.append((hi, lo))

exp_rows = []
for j in range(128):
    t = exp(mpf(j) / 128 * log(2))
    hi = f64(t)
    lo = f64(t - mpf(hi))
    assert abs(mpf(hi) - t) <= ldexp(mpf(1), -53) * 2  # within 1/2 ulp (hi in [1,2))
    err = abs(mpf(hi) + mpf(lo) - t)
    assert err <= mpf(2)**-104, (j, err)
    exp_rows.append((hi, lo))

def lit(x):
    r = repr(x)
    if r == '0.0':
        return '0.0'
    return r

print("/// [ln c_i as a multiple of 2^-32, the rest], c_i = 1 + (i + ½)/128 (mpmath, 200 bits).")
print("const LN_C: [[f64; 2]; 128] = [")
for hi, lo in ln_rows:
    print(f"    [{lit(hi)}, {lit(lo)}],")
print("];")
print("/// [2^(j/128) to the nearest f64, the rest to the nearest f64] (mpmath, 200 bits).")
print("const EXP2: [[f64; 2]; 128] = [")
for hi, lo in exp_rows:
    print(f"    [{lit(hi)}, {lit(lo)}],")
print("];")
