# Builds the bytes of a gRPC health check (grpc.health.v1.Health/Check for
# "ulysse.v1.Localizer") as raw HTTP/2 frames, for HAProxy's tcp-check.
import struct, sys
def frame(t, flags, stream, payload):
    return struct.pack(">I", len(payload))[1:] + bytes([t, flags]) + struct.pack(">I", stream) + payload
def lit(s):
    b = s.encode(); assert len(b) < 127
    return bytes([len(b)]) + b
preface = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n"
settings = frame(4, 0, 0, b"")
hpack = (bytes([0x83, 0x86]) + bytes([0x04]) + lit("/grpc.health.v1.Health/Check") + bytes([0x01]) + lit("ulysse")
         + bytes([0x0f, 0x10]) + lit("application/grpc") + bytes([0x00]) + lit("te") + lit("trailers"))
headers = frame(1, 0x4, 1, hpack)
service = b"ulysse.v1.Localizer"
msg = bytes([0x0a, len(service)]) + service
data = frame(0, 0x1, 1, b"\x00" + struct.pack(">I", len(msg)) + msg)
req = preface + settings + headers + data
if len(sys.argv) > 1 and sys.argv[1] == "hex":
    print(req.hex())
else:
    import socket
    host, port = sys.argv[1], int(sys.argv[2])
    s = socket.create_connection((host, port), timeout=2)
    s.sendall(req)
    buf = b""
    try:
        while b"\x00\x00\x00\x00\x02\x08" not in buf:
            d = s.recv(4096)
            if not d: break
            buf += d
    except socket.timeout:
        pass
    i = buf.find(b"\x00\x00\x00\x00\x02\x08")
    print("status byte:", buf[i+6] if i >= 0 else None, "received", len(buf))
