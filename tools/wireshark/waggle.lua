-- Wireshark/tshark dissector for waggle's pcap captures (waggle run
-- --pcap FILE, output.pcap, waggle emulate --pcap FILE).
--
-- A capture has link type USER0 (DLT 147). Each record is one transmission,
-- time-stamped with the simulated send time, and holds a 12-byte header
-- followed by the frame (layout in net/trace.h; multi-byte fields
-- little-endian):
--
--   offset size field
--     0     1   magic 0x57 ('W')
--     1     1   version (1)
--     2     2   frame length n, u16
--     4     4   sender's node id, u32
--     8     4   offered, u32: nodes within the channel's reach given the frame
--    12     n   the frame
--
-- A 6-byte frame is the paper's belief packet (robots/message.h):
--   0 cell x, 1 cell y, 2 state (1 unknown, 2 empty, 3 has_block),
--   3 reserved (0), 4 block id (0 = none), 5 pheromone byte.
-- The pheromone byte reads as tau = byte / 255 under comm.tau_encoding =
-- round or floor (the default), or byte / 10 under tenths (FORDYCA's
-- uint8(10 tau)); choose with -o waggle.tau_encoding:tenths.
-- Frames of any other length are shown as payload bytes.
--
-- Usage: tshark -X lua_script:tools/wireshark/waggle.lua -r capture.pcap
-- (see tools/wireshark/README.md).

local waggle = Proto("waggle", "waggle radio transmission")

local MAGIC = 0x57
local VERSION = 1
local HEADER = 12
local PACKET = 6

local states = { [1] = "unknown", [2] = "empty", [3] = "has_block" }

local f = waggle.fields
f.magic = ProtoField.uint8("waggle.magic", "Magic", base.HEX)
f.version = ProtoField.uint8("waggle.version", "Version", base.DEC)
f.length = ProtoField.uint16("waggle.length", "Frame length", base.DEC)
f.sender = ProtoField.uint32("waggle.sender", "Sender node", base.DEC)
f.offered = ProtoField.uint32("waggle.offered", "Offered to (nodes in reach)", base.DEC)
f.cell_x = ProtoField.uint8("waggle.cell_x", "Cell x", base.DEC)
f.cell_y = ProtoField.uint8("waggle.cell_y", "Cell y", base.DEC)
f.state = ProtoField.uint8("waggle.state", "State", base.DEC, states)
f.reserved = ProtoField.uint8("waggle.reserved", "Reserved", base.HEX)
f.block = ProtoField.uint8("waggle.block", "Block id", base.DEC)
f.pheromone = ProtoField.uint8("waggle.pheromone", "Pheromone byte", base.DEC)
f.tau = ProtoField.double("waggle.tau", "Tau")
f.payload = ProtoField.bytes("waggle.payload", "Payload")

local e_magic = ProtoExpert.new("waggle.bad_magic", "Not a waggle record (magic is not 0x57)",
                                expert.group.MALFORMED, expert.severity.ERROR)
local e_version = ProtoExpert.new("waggle.bad_version", "Unknown waggle record version",
                                  expert.group.UNDECODED, expert.severity.WARN)
local e_length = ProtoExpert.new("waggle.bad_length", "Frame length disagrees with the record",
                                 expert.group.MALFORMED, expert.severity.ERROR)
local e_state = ProtoExpert.new("waggle.bad_state", "Malformed packet: state is not 1, 2 or 3",
                                expert.group.MALFORMED, expert.severity.WARN)
local e_reserved = ProtoExpert.new("waggle.bad_reserved", "Malformed packet: reserved byte is not 0",
                                   expert.group.MALFORMED, expert.severity.WARN)
waggle.experts = { e_magic, e_version, e_length, e_state, e_reserved }

local TENTHS = 2
waggle.prefs.tau_encoding = Pref.enum("Pheromone encoding", 1,
  "How byte 5 carries tau (the scenario's comm.tau_encoding)",
  { { 1, "round", 1 }, { 2, "floor", 1 }, { 3, "tenths", TENTHS } }, false)

local function dissect_packet(buf, tree, pinfo)
  tree:add(f.cell_x, buf(0, 1))
  tree:add(f.cell_y, buf(1, 1))
  local st = tree:add(f.state, buf(2, 1))
  local state = buf(2, 1):uint()
  if states[state] == nil then st:add_proto_expert_info(e_state) end
  local rs = tree:add(f.reserved, buf(3, 1))
  if buf(3, 1):uint() ~= 0 then rs:add_proto_expert_info(e_reserved) end
  tree:add(f.block, buf(4, 1))
  tree:add(f.pheromone, buf(5, 1))
  local b = buf(5, 1):uint()
  local tau = (waggle.prefs.tau_encoding == TENTHS) and b / 10.0 or b / 255.0
  tree:add(f.tau, buf(5, 1), tau)
  return string.format("(%d, %d) %s block %d tau %.3f", buf(0, 1):uint(), buf(1, 1):uint(),
                       states[state] or ("state " .. state), buf(4, 1):uint(), tau)
end

function waggle.dissector(buf, pinfo, root)
  pinfo.cols.protocol = "waggle"
  local tree = root:add(waggle, buf())
  if buf:len() < HEADER then
    tree:add_proto_expert_info(e_length, "Record shorter than the 12-byte header")
    return
  end
  local m = tree:add(f.magic, buf(0, 1))
  if buf(0, 1):uint() ~= MAGIC then
    m:add_proto_expert_info(e_magic)
    return
  end
  local v = tree:add(f.version, buf(1, 1))
  if buf(1, 1):uint() ~= VERSION then
    v:add_proto_expert_info(e_version)
    return
  end
  local n = buf(2, 2):le_uint()
  local l = tree:add_le(f.length, buf(2, 2))
  tree:add_le(f.sender, buf(4, 4))
  tree:add_le(f.offered, buf(8, 4))
  local sender = buf(4, 4):le_uint()
  pinfo.cols.src = tostring(sender)
  if buf:len() - HEADER ~= n then
    l:add_proto_expert_info(e_length)
    return
  end
  local info
  if n == PACKET then
    info = dissect_packet(buf(HEADER, n):tvb(), tree, pinfo)
  elseif n > 0 then
    tree:add(f.payload, buf(HEADER, n))
    info = string.format("%d-byte frame", n)
  else
    info = "empty frame"
  end
  pinfo.cols.info = string.format("node %d, %d in reach: %s", sender, buf(8, 4):le_uint(), info)
  tree:append_text(string.format(", from node %d", sender))
end

-- Every USER0 record is decoded as waggle's, with no DLT_USER table entry
-- (Wireshark before 3.0 names the encapsulations `wtap`).
local encaps = wtap_encaps or wtap
DissectorTable.get("wtap_encap"):add(encaps.USER0, waggle)
