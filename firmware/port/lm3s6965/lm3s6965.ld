/* Linker script for the LM3S6965: 256 KiB flash at 0x0, 64 KiB SRAM at 0x20000000. */
/* SPDX-License-Identifier: MIT */

/* Main stack in bytes. Default 2 KiB; the deepest path today is selftest_ctl_hash() through
 * ctl_tick(), measured by stack painting at 744 B (MinSizeRel) and 1076 B (Debug). Counted in the
 * RAM budget (tests/board checks data + bss + stack <= 8 KiB). */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 2048;

MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 64K
}

ENTRY(Reset_Handler)

SECTIONS
{
    /* The core fetches the initial SP and the reset vector from address 0. */
    .isr_vector : {
        KEEP(*(.isr_vector))
    } > FLASH

    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    /* Unwind tables that libgcc objects may carry; C code never unwinds. */
    .ARM.exidx : {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > FLASH

    /* The stack sits at the bottom of SRAM and grows down towards 0x1FFFFFFF, reserved space on
     * this part: an overflow runs off the end of SRAM (a bus fault on silicon; QEMU ignores the
     * writes and the run dies in a lockup) instead of silently corrupting .data/.bss. */
    .stack (NOLOAD) : {
        . = ALIGN(8);
        . = . + STACK_SIZE;
        . = ALIGN(8);
        _estack = .;
    } > RAM

    .data : {
        . = ALIGN(4);
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : {
        . = ALIGN(4);
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    /* No heap: nothing may call malloc (newlib-nano would look for `end`; there is none). */

    /DISCARD/ : {
        *(.init .fini .ctors .dtors .init_array .fini_array .preinit_array)
    }
}
