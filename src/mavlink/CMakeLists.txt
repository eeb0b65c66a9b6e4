# MAVLink v2/v1 codec written for flyloc (docs/mavlink.md): framing, CRC, the messages flyloc
# reads and sends, a streaming parser. No I/O: bytes in, bytes out.
flyloc_module(NAME mavlink PUBLIC_DEPS flyloc::core)
