// Crumb datagram signatures (protocol/PROTOCOL.md, section 9): HMAC-SHA256 under welcome's crumb_key.
// The controller in this directory does not use the crumb channel; a Node controller that does signs
// what it sends with signDatagram and drops what verifyDatagram refuses.
'use strict';

const crypto = require('crypto');

const MAC_OPEN = Buffer.from(',"mac":"');
const MAC_CLOSE = Buffer.from('"}');
const MAC_HEX_DIGITS = 64;
const TAIL = MAC_OPEN.length + MAC_HEX_DIGITS + MAC_CLOSE.length;

function isCrumbKey(key) {
  return typeof key === 'string' && /^[0-9a-fA-F]{64}$/.test(key);
}

function mac(text, key) {
  return Buffer.from(crypto.createHmac('sha256', Buffer.from(key, 'hex')).update(text).digest('hex'));
}

// text: an encoded datagram (Buffer or string, a JSON object); returns the signed bytes
function signDatagram(text, key) {
  const data = Buffer.from(text);
  if (!isCrumbKey(key)) throw new Error('signDatagram: the key is not 64 hex digits');
  if (data.length === 0 || data[data.length - 1] !== 0x7d) throw new Error('signDatagram: not a JSON object');
  return Buffer.concat([data.subarray(0, data.length - 1), MAC_OPEN, mac(data, key), MAC_CLOSE]);
}

// the signed text (a Buffer) when the received bytes carry a valid mac under key, else null
function verifyDatagram(received, key) {
  const data = Buffer.from(received);
  if (!isCrumbKey(key) || data.length < TAIL + 1) return null;
  const start = data.length - TAIL;
  if (!data.subarray(start, start + MAC_OPEN.length).equals(MAC_OPEN)) return null;
  if (!data.subarray(data.length - MAC_CLOSE.length).equals(MAC_CLOSE)) return null;
  const signed = Buffer.concat([data.subarray(0, start), Buffer.from('}')]);
  const got = data.subarray(start + MAC_OPEN.length, start + MAC_OPEN.length + MAC_HEX_DIGITS);
  if (!crypto.timingSafeEqual(mac(signed, key), got)) return null;
  return signed;
}

module.exports = { isCrumbKey, signDatagram, verifyDatagram };
