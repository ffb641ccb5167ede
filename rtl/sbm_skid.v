// sbm_skid: AXI4-Stream register slice with a skid register (full throughput, both directions
// registered). s_tready is a flip-flop, so a downstream m_tready reaches only this module's registers
// and never the logic that decides what to send. Latency 1 clock; one beat per clock.
`default_nettype none
module sbm_skid #(
    parameter integer W = 32    // payload bits (tdata, tuser, tlast, ... packed)
) (
    input  wire         clk,
    input  wire         rst,
    input  wire [W-1:0] s_data,
    input  wire         s_valid,
    output reg          s_ready,
    output reg  [W-1:0] m_data,
    output reg          m_valid,
    input  wire         m_ready
`ifdef SBM_FORMAL_PORTS
    // formal only: the skid register, for the invariants of a module that contains this one (sbm_output)
    , output wire         f_skid_valid
    , output wire [W-1:0] f_skid_data
    , output wire         f_valid_ce      // the output enable's copy of m_valid
    , output wire         f_rdy           // the slice's own copy of s_ready
`endif
);
    reg [W-1:0] skid_data;
    reg         skid_valid;
`ifdef SBM_FORMAL_PORTS
    assign f_skid_valid = skid_valid;
    assign f_skid_data  = skid_data;
`endif
    // Accepted beats go to the output register when it is free this clock, to the skid register otherwise;
    // s_ready stays high while the skid register is empty. The output register's enable reads its own copy
    // of m_valid (m_valid_ce), so that the control flip-flops, which sit with the sender's logic, drive
    // no enable of the W data flip-flops, which sit with the receiver (on 09a40fd, A-norm-all's worst path
    // ran m_valid -> 48 + 87 tiles -> the enables of an output slice's 36 data bits).
    wire out_free = !m_valid || m_ready;
    reg  m_valid_ce;
`ifdef SBM_FORMAL_PORTS
    assign f_valid_ce = m_valid_ce;
`endif
    // The slice's own logic reads rdy, a copy of s_ready, so that its accept (rdy && s_valid) is not the
    // sender's handshake: synthesis would otherwise build s_ready && s_valid as one LUT with whatever the
    // sender computes from s_ready (on 5e276f6, A-all's worst path ran the obstacle pixel slice's s_ready
    // -> 68 tiles -> a LUT shared with the obstacle stage's fire, 196 loads -> back).
    reg  rdy;
`ifdef SBM_FORMAL_PORTS
    assign f_rdy = rdy;
`endif
    wire take     = rdy && s_valid;
    wire in_beat  = skid_valid || take;
    wire load_out = !m_valid_ce || m_ready;
    always @(posedge clk) begin
        if (rst) begin
            s_ready <= 1'b0; m_valid <= 1'b0; skid_valid <= 1'b0;
        end else begin
            if (out_free) begin
                m_valid    <= in_beat;
                skid_valid <= 1'b0;
            end else if (take) begin
                skid_valid <= 1'b1;
            end
            s_ready <= out_free ? 1'b1 : !in_beat;
        end
        if (load_out) m_data <= skid_valid ? skid_data : s_data;
        // loaded whenever ready (the skid register is then empty, and a beat that goes straight to m_data
        // leaves skid_valid low): its enable is a flip-flop, not m_valid and m_ready through a LUT
        if (rdy) skid_data <= s_data;
    end
    // the copies follow their originals' rules on enables of their own (load_out, equal to out_free since
    // the m_valid copies are equal; out_free || in_beat for rdy, which holds otherwise): an enable of its
    // own keeps Yosys from merging a copy with its original, which a keep attribute does not
    always @(posedge clk)
        if (rst) m_valid_ce <= 1'b0;
        else if (load_out) m_valid_ce <= in_beat;
    always @(posedge clk)
        if (rst) rdy <= 1'b0;
        else if (out_free || in_beat) rdy <= out_free;

`ifdef FORMAL
    // Properties (tb/formal/sbm_skid.sby, proved by k-induction). The upstream obeys AXI4-Stream: a beat
    // offered and not taken stays, unchanged. Then the output obeys it too, and the beats that leave are
    // the beats that entered, in order, none lost or repeated: a two-entry shadow queue of the accepted
    // payloads is compared with m_data and the skid register.
    reg f_past_valid = 1'b0;
    always @(posedge clk) f_past_valid <= 1'b1;
    always @(*) if (!f_past_valid) assume(rst);

    wire f_in  = s_valid && s_ready;
    wire f_out = m_valid && m_ready;
    always @(posedge clk) if (f_past_valid && !$past(rst) && $past(s_valid && !s_ready)) begin
        assume(s_valid);
        assume(s_data == $past(s_data));
    end

    reg [1:0]   f_count;          // beats inside: accepted and not yet delivered
    reg [W-1:0] f_q0, f_q1;       // their payloads, oldest first
    always @(posedge clk) begin
        if (rst) f_count <= 2'd0;
        else     f_count <= f_count + {1'b0, f_in} - {1'b0, f_out};
        if (f_out) f_q0 <= f_q1;
        if (f_in) begin
            if (f_count - {1'b0, f_out} == 2'd0) f_q0 <= s_data;
            else                                  f_q1 <= s_data;
        end
    end

    always @(posedge clk) if (f_past_valid && !$past(rst)) begin
        // output rules: a beat not taken stays, unchanged
        if ($past(m_valid && !m_ready)) begin
            assert(m_valid);
            assert(m_data == $past(m_data));
        end
    end
    always @(*) if (f_past_valid && !rst) begin
        assert(f_count <= 2'd2);                           // no overflow
        assert(m_valid == (f_count != 2'd0));              // a beat inside is offered: none stuck, none made up
        assert(m_valid_ce == m_valid);                     // the enable's copy
        assert(rdy == s_ready);                            // the accept's copy
        assert(skid_valid == (f_count == 2'd2));
        if (skid_valid) assert(!s_ready);                  // the skid register takes what m_data cannot
        if (m_valid)    assert(m_data == f_q0);            // the oldest beat is at the output ...
        if (skid_valid) assert(skid_data == f_q1);         // ... the next one in the skid register
    end
    always @(posedge clk) if (f_past_valid) begin
        if ($past(rst)) assert(!m_valid && !s_ready);      // the clock after reset takes nothing
        else            assert(s_ready == !skid_valid);    // then ready exactly while the skid register is free
    end

    // Not vacuous: both registers fill, a stalled beat is held, and full throughput is reachable.
    always @(posedge clk) if (f_past_valid && !rst) begin
        cover(skid_valid && m_valid && !m_ready);
        cover($past(f_in && f_out) && f_in && f_out);
        cover($past(skid_valid) && !skid_valid && m_valid);
    end
`endif
endmodule
`default_nettype wire
