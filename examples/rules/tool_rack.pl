/*  A user rule file for iras: two more actions, for the tool rack.

    Load it with  iras plan --rules examples/rules/tool_rack.pl 'fastened(block, clamp)'
    or            iras console --rules examples/rules/tool_rack.pl

    Rule files are loaded into the module `actions`: each action is one
    rule/3 clause in the form of Fig. 5 (see docs/task-planner.md):

        rule(Goal, template(Id, Name, Preconditions, UncertaintyCheck,
                            AddList, DeleteList), Posted) :- Body.
*/

%  change_tool: put the mounted parallel-jaw gripper into the rack slot the
%  tool leaves and mount the tool. The gripper must be empty (open).
rule(mounted(Tool),
     template(Id, change_tool(Tool, Rack, Slot),
              [ goal(_, Id, [in_rack(Tool, Rack, Slot), gripper(open)], [],
                     [reachable_rack(Rack, Slot)])
              ],
              uncertainty_check(none, []),
              [mounted(Tool), in_rack(parallel_jaw, Rack, Slot)],
              [in_rack(Tool, Rack, Slot), mounted(parallel_jaw)]),
     []) :-
    atom(Tool),
    cell:rack_slot(Rack, Slot, Tool).

%  fasten: drive the screws of a part fixtured in the clamp with the
%  screwdriver from the rack.
rule(fastened(Part, Fixture),
     template(Id, fasten(Part, Fixture),
              [ goal(_, Id, [fixtured(Part, Fixture, Pairs, Pos, FPos)], [], []),
                goal(_, Id, [mounted(screwdriver)], [], [reachable(screwdriver, FPos, 0.1)])
              ],
              uncertainty_check(none, []),
              [fastened(Part, Fixture)],
              []),
     [plan_var(Pos, fpos), plan_var(FPos, fpos)]) :-
    atom(Part),
    atom(Fixture),
    Pairs = [bottom-base, yneg-fixed_jaw].
