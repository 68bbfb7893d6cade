%YAML:1.0atv¡rix
   rows: 0
   cols: 5
 
:---1.0
---

K: !!ope,20 ]
