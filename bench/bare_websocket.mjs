// A bare WebSocket client over TCP for the serve benchmarks (no browser, Nagle off): the
// upgrade, masked text frames out, the server's unmasked (possibly fragmented) binary messages
// in, each split as the server frames them (u32 header length, JSON header, body). Without the
// browser's network service and IPC, its round trips are the server's share of a step.
import crypto from 'node:crypto';
import net from 'node:net';

// A client's text frame (masked, as RFC 6455 requires).
function textFrame(text) {
  const payload = Buffer.from(text), mask = crypto.randomBytes(4);
  const head = payload.length < 126 ? Buffer.from([0x81, 0x80 | payload.length])
    : Buffer.from([0x81, 0x80 | 126, payload.length >> 8, payload.length & 255]);
  return Buffer.concat([head, mask, Buffer.from(payload.map((b, i) => b ^ mask[i & 3]))]);
}

// Connects to HOST:PORT's /ws and calls onOpen() once the upgrade is answered. Returns
// ask(request, wanted): sends one request and resolves with the first message after it whose
// header `wanted` accepts, as { ms (from the write to the message's last byte), header, body }.
export function connectBareWebSocket(host, port, onOpen) {
  const sock = net.connect(Number(port), host);
  sock.setNoDelay(true);
  sock.write(`GET /ws HTTP/1.1\r\nHost: ${host}:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
    `Sec-WebSocket-Key: ${crypto.randomBytes(16).toString('base64')}\r\nSec-WebSocket-Version: 13\r\n\r\n`);

  let buffer = Buffer.alloc(0), upgraded = false, onMessage = null, message = [];
  sock.on('data', (data) => {
    buffer = Buffer.concat([buffer, data]);
    if (!upgraded) {
      const end = buffer.indexOf('\r\n\r\n');
      if (end < 0) return;
      upgraded = true;
      buffer = buffer.subarray(end + 4);
      onOpen();
    }
    for (;;) {  // server frames: unmasked; a message may come in fragments
      if (buffer.length < 2) return;
      let length = buffer[1] & 127, offset = 2;
      if (length === 126) [length, offset] = [buffer.readUInt16BE(2), 4];
      else if (length === 127) [length, offset] = [Number(buffer.readBigUInt64BE(2)), 10];
      if (buffer.length < offset + length) return;
      const fin = buffer[0] & 0x80, binary = (buffer[0] & 0x0f) === 2 || (buffer[0] & 0x0f) === 0;
      if (binary) message.push(buffer.subarray(offset, offset + length));  // text messages (e.g. "opening") are not answers
      buffer = buffer.subarray(offset + length);
      if (fin && message.length && onMessage) { const m = Buffer.concat(message); message = []; onMessage(m); }
    }
  });

  return (request, wanted = () => true) => new Promise((resolve) => {
    const t0 = process.hrtime.bigint();
    onMessage = (m) => {
      const n = m.readUInt32LE(0), header = JSON.parse(m.subarray(4, 4 + n).toString());
      if (!wanted(header)) return;
      resolve({ ms: Number(process.hrtime.bigint() - t0) / 1e6, header, body: m.subarray(4 + n) });
    };
    sock.write(textFrame(JSON.stringify(request)));
  });
}
