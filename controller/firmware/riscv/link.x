/* The image's layout on QEMU's RISC-V virt machine (firmware-riscv). The
   board's memory.x defines the regions FLASH (code and constants) and RAM
   (statics and stack), both in the machine's DRAM: QEMU's ELF loader puts
   every segment at its address, so .data needs no copy from flash. */
INCLUDE memory.x

ENTRY(_start)

SECTIONS
{
  .text : ALIGN(4)
  {
    KEEP(*(.text.start));
    *(.text.trap);
    *(.text .text.*);
  } > FLASH

  .rodata : ALIGN(4)
  {
    *(.srodata .srodata.*);
    *(.rodata .rodata.*);
  } > FLASH

  .data : ALIGN(4)
  {
    __sdata = .;
    *(.sdata .sdata.*);
    *(.data .data.*);
    . = ALIGN(4);
    __edata = .;
  } > RAM

  /* gp reaches 2 KiB either side (small data, if the compiler emits any). */
  PROVIDE(__global_pointer$ = __sdata + 0x800);

  .bss (NOLOAD) : ALIGN(4)
  {
    __sbss = .;
    *(.sbss .sbss.*);
    *(.bss .bss.*);
    *(COMMON);
    . = ALIGN(16);
    __ebss = .;
  } > RAM

  /* The stack: from the top of RAM down to the end of the statics. */
  _stack_end = __ebss;
  _stack_start = ORIGIN(RAM) + LENGTH(RAM);

  /DISCARD/ : { *(.eh_frame .eh_frame_hdr); }
}

ASSERT(_stack_start - _stack_end >= 64K, "less than 64 KiB of RAM left for the stack");
