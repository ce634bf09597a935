# Install rules and the CPack DEB package (issue 8, docs/packaging.md).
#
# One .deb per flavour, named deckhand_<version>_<debian arch>.deb, from that flavour's build
# tree: `cmake --build --preset <flavour> --target package` (or `cpack --config
# build/<flavour>/CPackConfig.cmake`). `cmake --install build/<flavour>` as root puts the same
# files in place without a package (no user is created then).

# A system daemon: binary in /usr/bin (the unit's ExecStart), config in /etc, unit in
# /lib/systemd/system (Debian 12's place). The config and unit paths are absolute, so a prefix
# other than /usr would leave ExecStart pointing at a binary that is not there.
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX /usr CACHE PATH "Install prefix (the systemd unit expects /usr)" FORCE)
endif()
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "CMAKE_INSTALL_PREFIX is ${CMAKE_INSTALL_PREFIX}: the installed "
                 "deckhand.service still runs /usr/bin/deckhand")
endif()

set(DECKHAND_DEB_MAINTAINER "deckhand maintainers <maintainers@deckhand.invalid>"
    CACHE STRING "Maintainer field of the .deb and its changelog")
# Debian-native version (no revision): the package is built from the project's own tree.
set(DECKHAND_DEB_VERSION ${PROJECT_VERSION})

# Debian architecture and systemd's name for the binary's architecture, from the toolchain.
set(_proc ${CMAKE_SYSTEM_PROCESSOR})
if(_proc MATCHES "^(x86_64|AMD64|amd64)$")
  set(DECKHAND_DEB_ARCH amd64)
  set(_syscall_arch x86-64)
elseif(_proc MATCHES "^(i[3-6]86|x86)$")
  set(DECKHAND_DEB_ARCH i386)
  set(_syscall_arch x86)
elseif(_proc MATCHES "^(aarch64|arm64)$")
  set(DECKHAND_DEB_ARCH arm64)
  set(_syscall_arch arm64)
elseif(_proc MATCHES "^arm")
  set(DECKHAND_DEB_ARCH armhf)
  set(_syscall_arch arm)
else()
  message(FATAL_ERROR "Packaging: no Debian architecture for CMAKE_SYSTEM_PROCESSOR ${_proc}")
endif()

set(_pkg ${PROJECT_SOURCE_DIR}/packaging)
set(_gen ${PROJECT_BINARY_DIR}/packaging)
file(MAKE_DIRECTORY ${_gen})

# The unit as installed: for the 32-bit flavours SystemCallArchitectures also names the
# binary's own architecture, so the i386 package works on an amd64 kernel and systemd
# (multiarch) and armhf on arm64 (a 32-bit userland on a 64-bit Raspberry Pi kernel is common);
# "native" alone would kill it with SIGSYS there.
file(READ ${PROJECT_SOURCE_DIR}/systemd/deckhand.service _unit)
if(NOT _unit MATCHES "\nSystemCallArchitectures=native\n")
  message(FATAL_ERROR "systemd/deckhand.service: no 'SystemCallArchitectures=native' line")
endif()
if(DECKHAND_DEB_ARCH MATCHES "^(i386|armhf)$")
  string(REPLACE "\nSystemCallArchitectures=native\n"
                 "\nSystemCallArchitectures=native ${_syscall_arch}\n" _unit "${_unit}")
endif()
file(CONFIGURE OUTPUT ${_gen}/deckhand.service CONTENT "${_unit}" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/systemd/deckhand.service)

# Debian policy: changelog and man page gzip -9 without a timestamp (-n), so the package is
# reproducible and lintian finds maximal compression.
configure_file(${_pkg}/changelog.in ${_gen}/changelog @ONLY)
foreach(_f changelog deckhand.1)
  if(_f STREQUAL changelog)
    set(_src ${_gen}/changelog)
  else()
    set(_src ${_pkg}/${_f})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_src})
  endif()
  execute_process(COMMAND gzip -9nc ${_src} OUTPUT_FILE ${_gen}/${_f}.gz RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "Packaging: gzip ${_src} failed")
  endif()
endforeach()

# conffiles: everything under /etc/deckhand, so dpkg keeps an administrator's edits on upgrade
# (and asks when both sides changed). Listed from the source tree, sorted for a stable file.
file(GLOB_RECURSE _conf RELATIVE ${PROJECT_SOURCE_DIR}/config CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/config/deckhand.toml ${PROJECT_SOURCE_DIR}/config/cameras/*
     ${PROJECT_SOURCE_DIR}/config/targets/*)
list(SORT _conf)
set(_conffiles "")
foreach(_f IN LISTS _conf)
  string(APPEND _conffiles "/etc/deckhand/${_f}\n")
endforeach()
file(CONFIGURE OUTPUT ${_gen}/conffiles CONTENT "${_conffiles}")

# ---- Install rules ---------------------------------------------------------------------------
install(TARGETS deckhand RUNTIME DESTINATION bin)
# deckhand.toml names its camera model relative to itself (cameras/...), so the tree keeps the
# shape of config/.
install(FILES config/deckhand.toml DESTINATION /etc/deckhand)
install(DIRECTORY config/cameras config/targets DESTINATION /etc/deckhand)
install(FILES ${_gen}/deckhand.service DESTINATION /lib/systemd/system)
install(FILES ${_pkg}/60-deckhand-gpio.rules DESTINATION /lib/udev/rules.d)
install(FILES ${_pkg}/copyright ${_gen}/changelog.gz README.md docs/packaging.md
        DESTINATION share/doc/deckhand)
install(FILES ${_gen}/deckhand.1.gz DESTINATION share/man/man1)
# The one lintian override (a static binary by design); its reason is in the file.
install(FILES ${_pkg}/lintian-overrides DESTINATION share/lintian/overrides RENAME deckhand)

# ---- CPack DEB -------------------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME deckhand)
set(CPACK_PACKAGE_VERSION ${DECKHAND_DEB_VERSION})
set(CPACK_PACKAGE_VENDOR "the deckhand developers")
set(CPACK_PACKAGE_CONTACT ${DECKHAND_DEB_MAINTAINER})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
set(CPACK_STRIP_FILES ON)
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
    GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${DECKHAND_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${DECKHAND_DEB_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Static binary: no shared-library dependencies. adduser for the system user,
# init-system-helpers for deb-systemd-helper / deb-systemd-invoke.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, init-system-helpers (>= 1.52)")
# CPack writes the summary as the synopsis line and the description below it.
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "vision landing daemon for quadrotors")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "deckhand lands a quadrotor by vision: a downward camera watches a moire or
H-marker landing target, the 6-DoF pose is fused with an IMU in an EKF, and
position and yaw loops drive the aircraft through the RC transmitter's trainer
port (PPM), or report the target to a PX4 or ArduPilot autopilot over MAVLink.
.
This package holds the statically linked daemon, its hardened systemd unit
(not enabled on install) and the default configuration in /etc/deckhand.")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${_pkg}/postinst ${_pkg}/prerm ${_pkg}/postrm
    ${_gen}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
include(CPack)
