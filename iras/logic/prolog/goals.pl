:- module(goals,
          [ goal/2,                    % ?Name, -Goal
            goal_name/1,               % ?Name
            kpeg_goal/2                % +K, -Goal
          ]).

/** <module> Named assembly goals

The goals iras knows by name, for `iras plan NAME` and the tests and
benchmarks. Each is a list of goal fluents (a conjunction) over the parts
of the geometry's model database (`iras/data/parts/`: `block`, `peg`) and
the cell's fixtures and areas (cell.pl).

  - `peg_in_block_clamp`: the goal of Sec. VII. The peg is the
    gripper-held object, the block is fixtured in the clamp with its bottom
    on the base plate and its `yneg` side on the fixed jaw; the mate is the
    peg's `shaft` in the block's `hole` (mate `peg_in_block_hole`).
  - `peg_in_block_table`: the same mate with the block standing on its
    bottom face in the regrasp area: no fixture.
  - `peg_in_block_stored`: the goal of Sec. VII, then the assembly is
    taken out of the clamp and put in the storage bin (needs unfixture,
    and the planner must order the unfixture after the mate).
  - `two_pegs_two_holes`: the block with two holes (model `block2`,
    `iras/data/parts/block2.json`) fixtured in the clamp and a peg (model
    `peg2`: the peg, with mates `peg2_in_block2_hole_1` and `_hole_2`) in
    each hole: pegs `peg_a` and `peg_b`.
  - `kpeg_K` (K = 1..6): K pegs into K different holes of the fixtured
    block `block_kh` (kpeg_goal/2), the benchmark family. `block_kh` is the
    six-hole block (model `block6`, `iras/data/parts/block6.json`, made by
    `scripts/make_block6.py`: `hole_1` .. `hole_3` in the row on the
    `yneg` side, `hole_4` .. `hole_6` in the other row, each row numbered
    from +x to -x) and `peg_1` .. `peg_6` are pegs of model `peg6`, whose
    mates `peg6_in_block6_hole_1` .. `_hole_6` put a peg in each hole:
    `peg_I` goes into `hole_I`, fixtured in the clamp as in the paper's
    goal.

Part instances (`peg_a`, `peg_1`, `block_kh`, ...) stand for their models
(cell:cell_part/2); a goal names the mate of the models (`peg6_in_block6_hole_2`
for `peg_2` in `block_kh`), so each peg's label sets are those of its own
hole.
*/

:- use_module(library(lists), [member/2, numlist/3]).
:- use_module(library(apply), [maplist/3]).
:- use_module(library(error), [must_be/2, domain_error/2]).

%!  goal_name(?Name:atom) is nondet.
%
%   Name is a named goal.
%
%   ```
%   ?- goal_name(peg_in_block_clamp).
%   true.
%   ```
goal_name(peg_in_block_clamp).
goal_name(peg_in_block_table).
goal_name(peg_in_block_stored).
goal_name(two_pegs_two_holes).
goal_name(Name) :-
    numlist(1, 6, Ks),
    member(K, Ks),
    format(atom(Name), "kpeg_~w", [K]).

%!  goal(?Name:atom, -Goal:list) is nondet.
%
%   Goal is the list of goal fluents named Name.
%
%   ```
%   ?- goal(peg_in_block_clamp, [G]), functor(G, F, A).
%   F = assembled, A = 8.
%   ```
goal(peg_in_block_clamp, [Goal]) :-
    clamp_mate(peg_in_hole_assembly, peg, block, hole, Goal).
goal(peg_in_block_table,
     [ assembled(peg_on_block_assembly,
                 gripper_held_object(peg),
                 placed_object(block, regrasp_area, block_bottom),
                 mate_faces([shaft_side-hole_wall, shoulder-top]),
                 mate_transform(peg_in_block_hole),
                 mate_vector([0, 0, -1]))
     ]).
goal(peg_in_block_stored, [Mate, placed(block, storage_bin, block_bottom, _)]) :-
    clamp_mate(peg_in_hole_assembly, peg, block, hole, Mate).
goal(two_pegs_two_holes, [G1, G2]) :-
    two_hole_mate(peg_a, hole_1, G1),
    two_hole_mate(peg_b, hole_2, G2).
goal(Name, Goals) :-
    atom(Name),
    atom_concat(kpeg_, KA, Name),
    atom_number(KA, K),
    kpeg_goal(K, Goals).

%!  kpeg_goal(+K:positive_integer, -Goal:list) is det.
%
%   Goal is the k-peg goal: K pegs `peg_1` ... `peg_K` (model `peg6`) into
%   the holes `hole_1` ... `hole_K` of the fixtured block `block_kh` (model
%   `block6`), peg `peg_I` into `hole_I` with mate `peg6_in_block6_hole_I`.
%
%   ```
%   ?- kpeg_goal(3, G), length(G, N).
%   N = 3.
%   ```
%
%   @error domain_error(between(1, 6), K) outside 1..6.
kpeg_goal(K, Goals) :-
    must_be(positive_integer, K),
    (   K =< 6 -> true ; domain_error(between(1, 6), K) ),
    numlist(1, K, Is),
    maplist(kpeg_hole_goal, Is, Goals).

%  A peg (model peg2) into one of the two holes of block2 (model block2),
%  fixtured in the clamp as in the paper's goal.
two_hole_mate(Peg, Hole, Goal) :-
    format(atom(Name), "~w_in_block2_~w", [Peg, Hole]),
    format(atom(Mate), "peg2_in_block2_~w", [Hole]),
    format(atom(Wall), "~w_wall", [Hole]),
    Goal = assembled(Name,
                     gripper_held_object(Peg),
                     fixtured_object(block2),
                     mate_faces([shaft_side-Wall, shoulder-top]),
                     mate_transform(Mate),
                     mate_vector([0, 0, -1]),
                     fixture(clamp),
                     contact_face_pairs([bottom-base, yneg-fixed_jaw])).

%  Peg peg_I (model peg6) into hole_I of block_kh (model block6).
kpeg_hole_goal(I, Goal) :-
    format(atom(Peg), "peg_~w", [I]),
    format(atom(Hole), "hole_~w", [I]),
    format(atom(Name), "peg_~w_in_block_kh", [I]),
    format(atom(Mate), "peg6_in_block6_~w", [Hole]),
    clamp_mate(Name, Peg, block_kh, Hole, Mate, Goal).

clamp_mate(Name, Peg, Block, Hole, Goal) :-
    clamp_mate(Name, Peg, Block, Hole, peg_in_block_hole, Goal).

clamp_mate(Name, Peg, Block, Hole, Mate,
           assembled(Name,
                     gripper_held_object(Peg),
                     fixtured_object(Block),
                     mate_faces([shaft_side-HoleWall, shoulder-top]),
                     mate_transform(Mate),
                     mate_vector([0, 0, -1]),
                     fixture(clamp),
                     contact_face_pairs([bottom-base, yneg-fixed_jaw]))) :-
    (   Hole == hole -> HoleWall = hole_wall ; format(atom(HoleWall), "~w_wall", [Hole]) ).
