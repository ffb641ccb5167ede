// sbm_skid: AXI4-Stream register slice with a skid register (full throughput, both directions
// registered). s_tready is a flip-flop, so a downstream m_tready reaches only this module's registers
// and never the logic that decides what to send. Latency 1 clock; one beat per clock.
`default_nettype none
module sbm_skid #(
    parameter integer W   = 32,   // payload bits (tdata, tuser, tlast, ... packed)
    parameter integer NCE = 1     // copies of m_valid for the output register's enable, 1 .. W: copy c
                                  // enables the c-th of NCE contiguous parts of m_data (below)
) (
    input  wire         clk,
    input  wire         rst,
    input  wire [W-1:0] s_data,
    input  wire         s_valid,
    output reg          s_ready,
    output wire [W-1:0] m_data,
    output reg          m_valid,
    input  wire         m_ready
`ifdef SBM_FORMAL_PORTS
    // formal only: the skid register, for the invariants of a module that contains this one (sbm_output)
    , output wire         f_skid_valid
    , output wire [W-1:0] f_skid_data
    , output wire         f_valid_ce      // the output enable's copy of m_valid
`endif
);
    reg [W-1:0] skid_data;
    reg         skid_valid;
`ifdef SBM_FORMAL_PORTS
    assign f_skid_valid = skid_valid;
    assign f_skid_data  = skid_data;
`endif
    // Accepted beats go to the output register when it is free this clock, to the skid register otherwise;
    // s_ready stays high while the skid register is empty. The output register's enable reads copies of
    // m_valid (m_valid_ce), so that the control flip-flops, which sit with the sender's logic, drive no
    // enable of the W data flip-flops, which sit with the receiver (on 09a40fd, A-norm-all's worst path ran
    // m_valid -> 48 + 87 tiles -> the enables of an output slice's 36 data bits). With NCE > 1 each part
    // of m_data has a copy and an enable LUT of its own, so that they can sit beside it when the receiver's
    // registers spread over the die (A-norm-all on b9339c9: one copy at x = 28, its LUT, 57 enables at
    // x = 120, 6.84 ns).
    wire out_free = !m_valid || m_ready;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [NCE-1:0] m_valid_ce;   // the copies side by side, read by the formal properties only
    /* verilator lint_on UNUSEDSIGNAL */
`ifdef SBM_FORMAL_PORTS
    assign f_valid_ce = m_valid_ce[0];
`endif
    wire in_beat = skid_valid || (s_ready && s_valid);   // a beat for the output register, if it is free
    always @(posedge clk) begin
        if (rst) begin
            s_ready <= 1'b0; m_valid <= 1'b0; skid_valid <= 1'b0;
        end else begin
            if (out_free) begin
                m_valid    <= in_beat;
                skid_valid <= 1'b0;
            end else if (s_ready && s_valid) begin
                skid_valid <= 1'b1;
            end
            s_ready <= out_free ? 1'b1 : !in_beat;
        end
        // loaded whenever s_ready (the skid register is then empty, and a beat that goes straight to m_data
        // leaves skid_valid low): its enable is a flip-flop, not m_valid and m_ready through a LUT
        if (s_ready) skid_data <= s_data;
    end
    genvar ci;
    generate
        for (ci = 0; ci < NCE; ci = ci + 1) begin : g_ce
            localparam integer LO = ci * W / NCE;
            localparam integer HI = (ci + 1) * W / NCE;
            reg  ce;                           // this part's copy of m_valid
            wire load_out = !ce || m_ready;    // equal to out_free, since the copies are equal
            reg  [HI-LO-1:0] part;
            always @(posedge clk) if (load_out) part <= skid_valid ? skid_data[HI-1:LO] : s_data[HI-1:LO];
            assign m_data[HI-1:LO] = part;
            // the copy follows m_valid's rule on its own enable: an enable of its own keeps Yosys from
            // merging it with m_valid or another copy, which a keep attribute does not
            always @(posedge clk)
                if (rst) ce <= 1'b0;
                else if (load_out) ce <= in_beat;
            assign m_valid_ce[ci] = ce;
        end
    endgenerate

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
        assert(m_valid_ce == {NCE{m_valid}});              // the enable's copies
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
