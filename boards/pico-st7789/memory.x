/* Raspberry Pi Pico: 2 MB of QSPI flash (the first 256 bytes are the
   second-stage bootloader, boot2) and 264 KB of SRAM. The firmware links
   into the first 66 KB (its goal; the linker fails if the statics do not
   fit, the firmware reports the stack it used): the other 198 KB are the
   application's. 66 KB, not 64, so that both cores' stacks hold the point-
   and spot-light path (README.md, "The clipping check"; run.sh checks). */
MEMORY {
    BOOT2 : ORIGIN = 0x10000000, LENGTH = 0x100
    FLASH : ORIGIN = 0x10000100, LENGTH = 2048K - 0x100
    RAM   : ORIGIN = 0x20000000, LENGTH = 66K
}

SECTIONS {
    .boot2 ORIGIN(BOOT2) :
    {
        KEEP(*(.boot2));
    } > BOOT2
} INSERT BEFORE .text;
