/*  A user action for iras, end to end: the rule (this file), its executor, its
    constraint evaluator and its goal judge (inspect.py beside it, same stem), and a
    scenario that uses it (inspect_block.json).

    Run it with
        iras run --scenario examples/inspect/inspect_block.json --seed 3
    or add it to any scenario:
        iras run --rules examples/inspect/inspect.pl \
                 --goal '[assembled(peg_in_hole_assembly, gripper_held_object(peg), fixtured_object(block), mate_faces([shaft_side-hole_wall, shoulder-top]), mate_transform(peg_in_block_hole), mate_vector([0, 0, -1]), fixture(clamp), contact_face_pairs([bottom-base, yneg-fixed_jaw])), inspected(block)]'

    Rule files are loaded into the module `actions`: each action is one
    rule/3 clause in the form of Fig. 5 (see docs/task-planner.md).
*/

%  inspect: look at a fixtured part with the gripper camera from straight
%  above (the gripper must be empty). The kinematic constraint viewable/2 is
%  posted for the execution planner: the camera can be brought Height metres
%  above the part's fixtured pose FPos.
rule(inspected(Part),
     template(Id, inspect(Part, FPos),
              [ goal(_, Id, [fixtured(Part, _Fixture, _Pairs, _Pos, FPos), gripper(open)],
                     [], [viewable(FPos, 0.45)])
              ],
              uncertainty_check(none, []),
              [inspected(Part)],
              []),
     [plan_var(FPos, fpos)]) :-
    atom(Part),
    actions:part(Part).
