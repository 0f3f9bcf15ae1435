/*
 * link.ld: QEMU mps2-an386 (Cortex-M4F): 4 MiB code memory at 0, 4 MiB SRAM
 * at 0x20000000 (as controller/firmware/boards/mps2-an386/memory.x). The
 * vector table sits at 0 (VTOR's reset value); .data is copied from flash
 * and .bss zeroed by reset_handler (src/startup.c); the stack is the top
 * STACK_SIZE bytes of RAM, growing down.
 */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 32K;

ENTRY(reset_handler)

SECTIONS
{
  .vectors ORIGIN(FLASH) :
  {
    KEEP(*(.vectors))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables (the image has no C++ and no unwinding; kept for the linker). */
  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .data : ALIGN(4)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH
  _sidata = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  _stack_top = ORIGIN(RAM) + LENGTH(RAM);
  _stack_bottom = _stack_top - STACK_SIZE;
  ASSERT(_ebss <= _stack_bottom, "the statics run into the stack")

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
