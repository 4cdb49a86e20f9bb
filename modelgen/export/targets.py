"""The targets an exported controller is built for: compiler, flags, and how its test program runs there."""

from __future__ import annotations

from dataclasses import dataclass

WARNINGS = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror")
PRECISIONS = ("double", "single")


@dataclass(frozen=True)
class Target:
    """A machine the library and its test program are built for (``make -C DIR test`` runs it there)."""

    name: str
    description: str
    cc: str  # the compiler (the exported Makefile's CC)
    ar: str
    size: str  # the binutils size tool
    arch: tuple[str, ...]  # machine flags
    ldflags: tuple[str, ...]  # link flags of the test program
    run: str  # how the test program runs: {exe} is its file
    precisions: tuple[str, ...]
    executable: str  # the test program's suffix
    board: bool = False  # a bare-metal board: startup code and linker script ship in board/
    cmake_system: str = ""  # CMAKE_SYSTEM_NAME / PROCESSOR of the toolchain file
    cmake_processor: str = ""
    timing: bool = False  # the test program also measures ns per step (meaningful natively only)


TARGETS = {
    "host": Target(
        "host",
        "this machine (x86-64 Linux here), gcc or clang",
        "gcc",
        "ar",
        "size",
        (),
        ("-lm",),
        "./{exe}",
        PRECISIONS,
        "",
        timing=True,
    ),
    "aarch64-linux": Target(
        "aarch64-linux",
        "64-bit ARM Linux (Raspberry Pi 4/5, Jetson, i.MX 8), gcc-aarch64-linux-gnu; tested under qemu-aarch64",
        "aarch64-linux-gnu-gcc",
        "aarch64-linux-gnu-ar",
        "aarch64-linux-gnu-size",
        (),
        ("-static", "-lm"),
        "qemu-aarch64 ./{exe}",
        PRECISIONS,
        "",
        cmake_system="Linux",
        cmake_processor="aarch64",
    ),
    "cortex-m4f": Target(
        "cortex-m4f",
        "ARM Cortex-M4 with single-precision FPU (STM32F4, nRF52, ...), gcc-arm-none-eabi; tested on QEMU's mps2-an386 "
        "board with semihosting",
        "arm-none-eabi-gcc",
        "arm-none-eabi-ar",
        "arm-none-eabi-size",
        ("-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"),
        ("--specs=rdimon.specs", "-Tboard/mps2_an386.ld", "-lm"),
        "qemu-system-arm -M mps2-an386 -nographic -semihosting -kernel {exe}",
        ("single",),
        ".elf",
        board=True,
        cmake_system="Generic",
        cmake_processor="arm",
    ),
}
