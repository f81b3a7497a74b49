/* Forced in (-include) only by build_fmu.py's x86-64 Linux build, so that the
 * shipped binary loads on glibc 2.17 and newer (RHEL/CentOS 7, Debian 10,
 * Ubuntu 18.04): a libm function whose default symbol version is newer than
 * 2.17 is bound to its original x86-64 version. glibc 2.29 gave pow a new
 * default version only to drop the SVID error handling (matherr); both
 * versions compute with the same code. A rebuild from sources does not need
 * this header: it links against whatever glibc it is built on. */
#ifndef SEAT_GLIBC_COMPAT_H
#define SEAT_GLIBC_COMPAT_H
#if defined(__x86_64__) && defined(__linux__)
__asm__(".symver pow,pow@GLIBC_2.2.5");
#endif
#endif
