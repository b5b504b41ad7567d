/* Raspberry Pi Pico: 2 MB of QSPI flash (the first 256 bytes are the
   second-stage bootloader, boot2), 264 KB of SRAM of which this firmware
   uses the 256 KB striped banks. */
MEMORY {
    BOOT2 : ORIGIN = 0x10000000, LENGTH = 0x100
    FLASH : ORIGIN = 0x10000100, LENGTH = 2048K - 0x100
    RAM   : ORIGIN = 0x20000000, LENGTH = 256K
}

SECTIONS {
    .boot2 ORIGIN(BOOT2) :
    {
        KEEP(*(.boot2));
    } > BOOT2
} INSERT BEFORE .text;
