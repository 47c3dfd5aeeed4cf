# Shared part of the Linux cross toolchain files (included by <triplet>.cmake, not used directly).
# Expects CRANE_CROSS_TRIPLET and CRANE_CROSS_QEMU to be set by the including file.
#
# Compilers: Debian's gcc-<triplet> packages (apt-get install gcc-aarch64-linux-gnu ...).
# Sysroot:   Debian's cross libc lives in /usr/<triplet>. Target libraries that Debian does not
#            ship as cross packages (cmocka, inih, LCM and its glib closure) are Debian's own
#            <arch> .debs, unpacked by tools/run_cross_tests.sh with dpkg-deb -x into
#            CRANE_CROSS_ROOT (default ~/.cache/craneopt-cross/<triplet>/root): the user's dpkg
#            database and apt configuration are never touched (docs/DEPLOYMENT.md). Both are
#            searched for target libraries and headers only; programs (python3, cantools) always
#            come from the host.
# Tests:     CMAKE_CROSSCOMPILING_EMULATOR makes ctest run every add_test(COMMAND <target>) under
#            qemu-user (Debian qemu-user-static), so no binfmt_misc registration is needed.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${CRANE_CROSS_TRIPLET}-gcc)
set(CMAKE_AR ${CRANE_CROSS_TRIPLET}-ar CACHE FILEPATH "cross ar")
set(CMAKE_RANLIB ${CRANE_CROSS_TRIPLET}-ranlib CACHE FILEPATH "cross ranlib")
set(CMAKE_STRIP ${CRANE_CROSS_TRIPLET}-strip CACHE FILEPATH "cross strip")

if(NOT DEFINED CRANE_CROSS_ROOT)
  if(DEFINED ENV{CRANE_CROSS_ROOT})
    set(CRANE_CROSS_ROOT $ENV{CRANE_CROSS_ROOT})
  elseif(DEFINED ENV{XDG_CACHE_HOME})
    set(CRANE_CROSS_ROOT $ENV{XDG_CACHE_HOME}/craneopt-cross/${CRANE_CROSS_TRIPLET}/root)
  else()
    set(CRANE_CROSS_ROOT $ENV{HOME}/.cache/craneopt-cross/${CRANE_CROSS_TRIPLET}/root)
  endif()
endif()
# try_compile projects see the same root
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES CRANE_CROSS_ROOT)
set(_crane_libdirs ${CRANE_CROSS_ROOT}/usr/lib/${CRANE_CROSS_TRIPLET}:${CRANE_CROSS_ROOT}/lib/${CRANE_CROSS_TRIPLET})

set(CMAKE_FIND_ROOT_PATH /usr/${CRANE_CROSS_TRIPLET} ${CRANE_CROSS_ROOT})
set(CMAKE_LIBRARY_ARCHITECTURE ${CRANE_CROSS_TRIPLET})
# the unpacked shared libraries' own dependencies (e.g. liblcm -> libglib) resolve at link time
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_crane_libdirs}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_crane_libdirs}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# pkg-config, when a consumer uses it, must look at the target's .pc files only
set(ENV{PKG_CONFIG_LIBDIR} ${CRANE_CROSS_ROOT}/usr/lib/${CRANE_CROSS_TRIPLET}/pkgconfig:${CRANE_CROSS_ROOT}/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${CRANE_CROSS_ROOT})

find_program(CRANE_QEMU_USER NAMES ${CRANE_CROSS_QEMU}-static ${CRANE_CROSS_QEMU})
if(CRANE_QEMU_USER)
  # -L: the target's ld.so and libc; -E: the guest loader also finds the unpacked libraries
  set(CMAKE_CROSSCOMPILING_EMULATOR ${CRANE_QEMU_USER} -L /usr/${CRANE_CROSS_TRIPLET}
      -E LD_LIBRARY_PATH=${_crane_libdirs})
endif()
