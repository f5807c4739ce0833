// Mixed-cell test mesh (gmsh built-in kernel):
//  block A x,y,z in [0,1]: structured hexes (extrusion with Layers + Recombine)
//  block B z in [1,2]: unstructured tets sharing A's quad face -> gmsh inserts pyramids
//  block C x in [1.5,2.5]: unstructured triangle surface extruded with Layers + Recombine -> prisms
Point(1) = {0, 0, 0, 0.25};
l[] = Extrude {1, 0, 0} { Point{1}; Layers{4}; };
s[] = Extrude {0, 1, 0} { Line{l[1]}; Layers{4}; Recombine; };
v1[] = Extrude {0, 0, 1} { Surface{s[1]}; Layers{4}; Recombine; };
v2[] = Extrude {0, 0, 1} { Surface{v1[0]}; };
Point(301) = {1.5,0,0,0.3}; Point(302) = {2.5,0,0,0.3}; Point(303) = {2.5,1,0,0.3}; Point(304) = {1.5,1,0,0.3};
Line(301) = {301,302}; Line(302) = {302,303}; Line(303) = {303,304}; Line(304) = {304,301};
Curve Loop(305) = {301,302,303,304}; Plane Surface(306) = {305};
v3[] = Extrude {0, 0, 1} { Surface{306}; Layers{4}; Recombine; };
Physical Volume("hex") = {v1[1]};
Physical Volume("tetpyr") = {v2[1]};
Physical Volume("prism") = {v3[1]};
